#include "g0lab/io/measurement_files.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/io/atomic_file.hpp"
#include "g0lab/io/results.hpp"

#include <fmt/format.h>

namespace g0lab::io {

namespace {

nlohmann::json conditioning_json(const ProbeConditioning& c, const ConditioningResult& done) {
  nlohmann::json j = {{"unload_fraction", c.unload_fraction},
                      {"rest_friction", c.rest_friction},
                      {"steps_per_phase", c.steps},
                      {"steps", done.steps},
                      {"void_ratio_change", done.void_ratio_change}};
  if (c.unload_fraction > 0.0) {
    j["unloaded_p_kPa"] = done.unloaded_stress / 1e3;
    j["reloaded_p_kPa"] = done.reloaded_stress / 1e3;
  }
  if (c.rest_friction > 0.0)
    j["rested_p_kPa"] = done.rested_stress / 1e3;
  return j;
}

} // namespace

nlohmann::json to_json(const OrientationHistogram& h) {
  std::vector<double> edges90, edges180;
  for (std::size_t k = 0; k <= h.angle_to_x.size(); ++k)
    edges90.push_back(k * h.bin_width_deg);
  for (std::size_t k = 0; k <= h.xz_projection.size(); ++k)
    edges180.push_back(k * h.bin_width_deg);
  return {{"bin_edges_deg", edges90},
          {"angle_to_x", h.angle_to_x},
          {"xz_projection_edges_deg", edges180},
          {"xz_projection", h.xz_projection}};
}

nlohmann::json to_json(const Microstructure& m) {
  nlohmann::json j = to_json(m.state);
  j["orientation_histogram"] = to_json(m.orientation);
  if (m.friction)
    j["mobilised_friction"] = to_json(*m.friction);
  return j;
}

nlohmann::json to_json(const AnalysisReport& a) {
  nlohmann::json j = to_json(a.prepared);
  j["clumps"] = a.clumps;
  j["subspheres"] = a.subspheres;
  return j;
}

nlohmann::json to_json(const ProbeReport& p) {
  const ProbeSettings& settings = p.settings;
  const ProbeResult& r = p.result;
  nlohmann::json j;
  j["microstructure"] = to_json(p.prepared);
  if (p.start) {
    j["microstructure_start"] = to_json(*p.start);
    if (p.start->friction)
      j["mobilised_friction_start"] = to_json(*p.start->friction);
  }
  if (settings.conditioning.any())
    j["conditioning"] = conditioning_json(settings.conditioning, r.conditioning);
  if (settings.shear) // simple shear of a periodic cell: G0 is G_ab, nu0 null
    j["shear"] =
        fmt::format("{}{}", axis_name((*settings.shear)[0]), axis_name((*settings.shear)[1]));
  else
    j["axis"] = axis_name(settings.axis);
  j.update(to_json(p.answer()));
  j["gamma_final"] = r.curve.back().gamma - r.curve.front().gamma;
  j["strain_rate"] = settings.strain_rate;
  j["gamma_levels"] = settings.gamma_levels; // as asked; "levels" holds each fit's last gamma
  j["sliding_fraction"] = r.max_sliding_fraction;
  j["sliding_fraction_initial"] = r.initial_sliding_fraction;
  j["residual_unbalanced_ratio"] = r.residual_ratio;
  j["drift_rate"] = r.drift_rate;
  j["drift_holds"] = r.holds;
  j["crept"] = r.crept;
  j["drift_rates_per_s"] = r.drift_rates;
  j["creep_uncertainty"] = r.creep_uncertainty;
  j["p0_kPa"] = settings.confining_pressure / 1e3;
  const StateMeasures& prepared = p.prepared.state;
  j["e0"] = prepared.void_ratio;
  j["cn_particle"] = prepared.cn_particle.raw;
  j["cn_sphere"] = prepared.cn_sphere.raw;
  j["cn_particle_mech"] = prepared.cn_particle.mechanical;
  j["cn_sphere_mech"] = prepared.cn_sphere.mechanical;
  j["steps"] = r.steps;
  j["time_step_s"] = settings.time_step;
  j["wall_time_s"] = r.wall_time;
  j["threads"] = p.threads;
  j["linearity_deviation"] = p.linearity_deviation;
  j["small_strain"] = p.small_strain;
  for (const LevelResult& l : r.levels) {
    nlohmann::json level = to_json(l);
    level["gamma"] = l.gamma;
    j["levels"].push_back(level);
  }
  if (const auto& c = p.rate_check)
    j["rate_check"] = {{"G0_half_rate_MPa", c->half_rate.g0 / 1e6},
                       {"nu0_half_rate", c->half_rate.nu0},
                       {"relative_change", c->relative_change},
                       {"quasi_static", c->quasi_static}};
  return j;
}

void write_probe_csv(const ProbeResult& r, const std::filesystem::path& path, bool shear) {
  // A simple-shear probe adds its shear stress (gamma is then its shear strain).
  std::string out = "step,time_s,eps_x,eps_y,eps_z,sigma_x_kPa,sigma_y_kPa,sigma_z_kPa,gamma,"
                    "sliding_fraction,unbalanced_ratio";
  out += shear ? ",tau_kPa\n" : "\n";
  for (const auto& p : r.curve) {
    out += fmt::format("{},{:.9g},{:.9e},{:.9e},{:.9e},{:.9f},{:.9f},{:.9f},{:.9e},{:.5f},{:.4g}",
                       p.step, p.time, p.strain[0], p.strain[1], p.strain[2], p.stress[0] / 1e3,
                       p.stress[1] / 1e3, p.stress[2] / 1e3, p.gamma, p.sliding_fraction,
                       p.unbalanced_ratio);
    out += shear ? fmt::format(",{:.9f}\n", p.shear_stress / 1e3) : "\n";
  }
  write_atomically(path, out);
}

StoredAnalysis read_analysis_file(const std::filesystem::path& path) {
  const nlohmann::json j = read_json(path);
  StoredAnalysis a;
  a.orientation_histogram = j.at("orientation_histogram");
  if (j.contains("mobilised_friction"))
    a.friction = mobilised_friction_from_json(j["mobilised_friction"]);
  return a;
}

StoredProbe read_probe_file(const std::filesystem::path& path) {
  const nlohmann::json j = read_json(path);
  StoredProbe p;
  p.strain_rate = j.value("strain_rate", 0.0);
  p.gamma_levels_recorded = j.contains("gamma_levels");
  if (p.gamma_levels_recorded)
    p.gamma_levels = j["gamma_levels"].get<std::vector<double>>();
  else
    for (const auto& l : j.value("levels", nlohmann::json::array()))
      p.gamma_levels.push_back(l.at("gamma"));
  p.conditioned = j.contains("conditioning");
  const nlohmann::json done = j.value("conditioning", nlohmann::json::object());
  p.conditioning.unload_fraction = done.value("unload_fraction", 0.0);
  p.conditioning.rest_friction = done.value("rest_friction", 0.0);
  p.conditioning.steps = done.value("steps_per_phase", std::int64_t{0});
  if (j.contains("rate_check"))
    p.rate_change = j["rate_check"].at("relative_change").get<double>();
  p.g0_mpa = number_or_nan(j, "G0_MPa");
  p.nu0 = number_or_nan(j, "nu0");
  p.g0_secant_mpa = number_or_nan(j, "G0_secant_MPa");
  p.sliding_fraction = j.at("sliding_fraction").get<double>();
  p.small_strain = j.value("small_strain", true);
  p.linearity_deviation = j.value("linearity_deviation", 0.0);
  p.drift_holds = j.value("drift_holds", 1);
  p.drift_rate = j.value("drift_rate", 0.0);
  p.crept = j.value("crept", false);
  p.creep_uncertainty = j.value("creep_uncertainty", 0.0);
  p.wall_time_s = j.at("wall_time_s").get<double>();
  if (j.contains("microstructure_start")) {
    const nlohmann::json& m = j["microstructure_start"];
    p.e0_start = m.at("e0").get<double>();
    p.cn_particle_start = m.at("cn_particle").get<double>();
    p.cn_sphere_start = m.at("cn_sphere").get<double>();
  }
  if (j.contains("mobilised_friction_start"))
    p.friction_start = mobilised_friction_from_json(j["mobilised_friction_start"]);
  return p;
}

} // namespace g0lab::io
