#include "g0lab/study/measure_jobs.hpp"

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/analysis/orientation.hpp"
#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/atomic_file.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/protocol/probe.hpp"

#include <cmath>
#include <fmt/format.h>

namespace g0lab::study {

namespace {

nlohmann::json microstructure(const Specimen& s, double skin) {
  // One contact list for both measures.
  const NeighborList list = stored_contacts(s, skin);
  nlohmann::json j = io::to_json(measure_state(s, list));
  const auto h = orientation_histogram(s);
  std::vector<double> edges90, edges180;
  for (std::size_t k = 0; k <= h.angle_to_x.size(); ++k)
    edges90.push_back(k * h.bin_width_deg);
  for (std::size_t k = 0; k <= h.xz_projection.size(); ++k)
    edges180.push_back(k * h.bin_width_deg);
  j["orientation_histogram"] = {{"bin_edges_deg", edges90},
                                {"angle_to_x", h.angle_to_x},
                                {"xz_projection_edges_deg", edges180},
                                {"xz_projection", h.xz_projection}};
  if (s.material.friction > 0.0)
    j["mobilised_friction"] =
        io::to_json(mobilised_friction(touching_contacts(s, list), s.material.friction));
  return j;
}

// Settings the preparation used, as the probe must step the specimen the same way.
ProbeSettings probe_settings(const std::filesystem::path& dir, const ProbeOptions& o) {
  const auto summary = io::read_json(dir / "summary.json");
  const auto input = io::read_json(dir / "input.json");
  const auto& prep = input.at("preparation");
  ProbeSettings p;
  p.axis = o.axis;
  p.strain_rate = o.strain_rate;
  p.max_holds = o.max_holds;
  p.gamma_levels = o.gamma_levels;
  p.confining_pressure = summary.at("p0_kPa").get<double>() * 1e3;
  p.time_step = summary.at("time_step_s").get<double>();
  p.skin = prep.at("skin_mm").get<double>() * 1e-3;
  p.servo.gain = prep.at("servo_gain").get<double>();
  p.servo.max_strain_rate = prep.at("max_strain_rate_per_s").get<double>();
  p.servo.approach_strain_rate = p.servo.max_strain_rate; // no approach phase in a probe
  p.conditioning = o.conditioning;
  return p;
}

void write_probe_csv(const ProbeResult& r, const std::filesystem::path& path) {
  std::string out = "step,time_s,eps_x,eps_y,eps_z,sigma_x_kPa,sigma_y_kPa,sigma_z_kPa,gamma,"
                    "sliding_fraction,unbalanced_ratio\n";
  for (const auto& p : r.curve)
    out += fmt::format("{},{:.9g},{:.9e},{:.9e},{:.9e},{:.9f},{:.9f},{:.9f},{:.9e},{:.5f},{:.4g}\n",
                       p.step, p.time, p.strain[0], p.strain[1], p.strain[2], p.stress[0] / 1e3,
                       p.stress[1] / 1e3, p.stress[2] / 1e3, p.gamma, p.sliding_fraction,
                       p.unbalanced_ratio);
  io::write_atomically(path, out);
}

} // namespace

nlohmann::json analyse_directory(const std::filesystem::path& dir) {
  const Specimen s = io::load_specimen(dir / "specimen");
  const auto input = io::read_json(dir / "input.json");
  nlohmann::json j = microstructure(s, input.at("preparation").at("skin_mm").get<double>() * 1e-3);
  j["clumps"] = s.clumps.size();
  j["subspheres"] = s.spheres.size();
  io::write_json(j, dir / "analysis.json");
  return j;
}

nlohmann::json probe_directory(const std::filesystem::path& dir, const ProbeOptions& o,
                               Reporter& reporter) {
  if (o.axis < 0 || o.axis > 2)
    throw InputError("--axis", "must be x, y or z");
  if (!(o.strain_rate > 0.0))
    throw InputError("--strain-rate", "must be positive");
  for (double g : o.gamma_levels)
    if (!(g > 0.0 && g < 1e-2))
      throw InputError("--gamma", "levels must be in (0, 1e-2)");
  const ProbeSettings settings = probe_settings(dir, o);
  const std::string task = fmt::format("probe {}", axis_name(o.axis));
  const auto sink = [&](const HistoryRow& row) { reporter.stage_row(task, row); };

  Specimen s = io::load_specimen(dir / "specimen");
  check_conditioning(settings.conditioning, s.material.friction);
  nlohmann::json j;
  j["microstructure"] = microstructure(s, settings.skin);
  // The held state (the same for every axis; the rate sets the creep limit) is what the linear
  // solve measures, and where the mobilised friction matters: the contacts the probe starts from.
  // A conditioning changes the packing (a rest at a smaller friction compacts a loose one), so
  // the held state's own microstructure goes beside the prepared one.
  const ProbeResult r = run_probe(s, settings, sink, [&](const Specimen& held) {
    io::save_specimen(held, dir / "probe_start");
    j["microstructure_start"] = microstructure(held, settings.skin);
    if (j["microstructure_start"].contains("mobilised_friction"))
      j["mobilised_friction_start"] = j["microstructure_start"]["mobilised_friction"];
  });
  reporter.task_done(task);
  if (settings.conditioning.any()) {
    const ProbeConditioning& c = settings.conditioning;
    const ConditioningResult& done = r.conditioning;
    j["conditioning"] = {{"unload_fraction", c.unload_fraction},
                         {"rest_friction", c.rest_friction},
                         {"steps_per_phase", c.steps},
                         {"steps", done.steps},
                         {"void_ratio_change", done.void_ratio_change}};
    if (c.unload_fraction > 0.0) {
      j["conditioning"]["unloaded_p_kPa"] = done.unloaded_stress / 1e3;
      j["conditioning"]["reloaded_p_kPa"] = done.reloaded_stress / 1e3;
    }
    if (c.rest_friction > 0.0)
      j["conditioning"]["rested_p_kPa"] = done.rested_stress / 1e3;
  }
  const LevelResult& last = r.levels.back();
  j["axis"] = axis_name(o.axis);
  j.update(io::to_json(last));
  j["gamma_final"] = r.curve.back().gamma - r.curve.front().gamma;
  j["strain_rate"] = settings.strain_rate;
  j["gamma_levels"] = settings.gamma_levels; // as asked; "levels" holds each fit's last gamma
  j["sliding_fraction"] = r.max_sliding_fraction;
  j["sliding_fraction_initial"] = r.initial_sliding_fraction;
  j["residual_unbalanced_ratio"] = r.residual_ratio;
  j["drift_rate"] = r.drift_rate;
  j["drift_holds"] = r.holds;
  j["p0_kPa"] = settings.confining_pressure / 1e3;
  j["e0"] = j["microstructure"]["e0"];
  for (const char* key : {"cn_particle", "cn_sphere", "cn_particle_mech", "cn_sphere_mech"})
    j[key] = j["microstructure"][key];
  j["steps"] = r.steps;
  j["time_step_s"] = settings.time_step;
  j["wall_time_s"] = r.wall_time;
  j["threads"] = thread_count();
  // A response that leaves the small-strain range (many contacts sliding, a collapsing fabric)
  // shows as a gap between the secant and least-squares moduli, whatever gamma says.
  const double deviation = std::abs(last.g0_secant / last.g0 - 1.0);
  j["linearity_deviation"] = deviation;
  j["small_strain"] = deviation <= o.linearity_tolerance;
  if (deviation > o.linearity_tolerance)
    reporter.warning(fmt::format(
        "the secant G0 differs from the least-squares G0 by {:.1f} % (> {:.0f} %) with {:.0f} % "
        "of the contacts sliding: this is not a small-strain response; check the specimen's "
        "stability or probe to a smaller --gamma",
        100 * deviation, 100 * o.linearity_tolerance, 100 * r.max_sliding_fraction));
  for (const auto& l : r.levels) {
    nlohmann::json level = io::to_json(l);
    level["gamma"] = l.gamma;
    j["levels"].push_back(level);
  }
  if (o.check_rate) {
    ProbeSettings half = settings;
    half.strain_rate *= 0.5;
    Specimen again = io::load_specimen(dir / "specimen");
    const ProbeResult slow = run_probe(again, half, sink);
    reporter.task_done(task);
    const double g_half = slow.levels.back().g0;
    const double change = std::abs(g_half - last.g0) / last.g0;
    j["rate_check"] = {{"G0_half_rate_MPa", g_half / 1e6},
                       {"nu0_half_rate", slow.levels.back().nu0},
                       {"relative_change", change},
                       {"quasi_static", change <= o.rate_tolerance}};
    if (change > o.rate_tolerance)
      reporter.warning(fmt::format("halving the probe rate changed G0 by {:.2f} % (> {:.1f} %): "
                                   "the probe is not quasi-static; lower --strain-rate",
                                   100 * change, 100 * o.rate_tolerance));
  }
  const std::string suffix = o.axis == 2 ? "" : fmt::format("_{}", axis_name(o.axis));
  write_probe_csv(r, dir / ("probe" + suffix + ".csv"));
  io::write_json(j, dir / ("probe" + suffix + ".json"));
  return j;
}

} // namespace g0lab::study
