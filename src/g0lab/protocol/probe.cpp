#include "g0lab/protocol/probe.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/stop_request.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace g0lab {

namespace {

// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  const double denom = n * sxx - sx * sx;
  return denom != 0.0 ? (n * sxy - sx * sy) / denom : 0.0;
}

std::array<int, 2> lateral_axes(int axis) {
  return {(axis + 1) % 3, (axis + 2) % 3};
}

ProbePoint probe_point(const Simulation& sim, const std::array<double, 3>& length0,
                       const ProbeSettings& settings) {
  const Specimen& s = sim.specimen();
  ProbePoint p;
  p.step = s.step;
  p.time = s.time;
  for (int a = 0; a < 3; ++a) {
    p.strain[a] = (length0[a] - s.boundary_length(a)) / length0[a];
    p.stress[a] = s.boundary_stress(a);
  }
  if (settings.shear) {
    // The cell was diagonal at the start: h_ab / h_bb is the engineering shear strain, and the
    // shear stress along it is the tension-positive one, minus the compressive-positive stress.
    const auto [a, b] = *settings.shear;
    p.gamma = s.cell->h(a, b) / s.cell->h(b, b);
    p.shear_stress = -s.cell->stress(a, b);
  } else {
    const auto lat = lateral_axes(settings.axis);
    p.gamma = p.strain[settings.axis] - 0.5 * (p.strain[lat[0]] + p.strain[lat[1]]);
  }
  const auto& st = sim.stats();
  p.sliding_fraction = st.contacts > 0 ? static_cast<double>(st.sliding) / st.contacts : 0.0;
  p.unbalanced_ratio = sim.unbalanced_ratio();
  return p;
}

// Holds every wall at p0 for `steps`, sampling the strains into `record` every 10 steps.
// A probe writes its files when it ends: stopped, it leaves the prepared specimen to start again
// from, which gives the same bits.
void stop_if_asked() {
  throw_if_stop_requested("the probe saved nothing; run the same command again to probe the "
                          "prepared specimen from its start");
}

void hold(Simulation& sim, std::int64_t steps, DriftRecord& record) {
  record.start_hold();
  for (std::int64_t k = 0; k < steps; ++k) {
    stop_if_asked();
    sim.step(k + 1 == steps); // the caller logs the ratio after the hold
    if (k % 10 == 0)
      record.add(sim.specimen().time, sim.specimen());
  }
}

double mean_wall_stress(const Specimen& s) {
  return (s.boundary_stress(0) + s.boundary_stress(1) + s.boundary_stress(2)) / 3.0;
}

void run_steps(Simulation& sim, std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) {
    stop_if_asked();
    sim.step(k + 1 == steps);
  }
}

// The probe's conditioning (ProbeConditioning), all walls servo-controlled throughout.
ConditioningResult condition(Simulation& sim, Specimen& specimen, const ProbeSettings& settings) {
  const ProbeConditioning& c = settings.conditioning;
  const double p0 = settings.confining_pressure;
  const double e_before = specimen.void_ratio();
  const std::int64_t step0 = specimen.step;
  ConditioningResult out;
  if (c.unload_fraction > 0.0) {
    sim.drives = servo_all((1.0 - c.unload_fraction) * p0);
    run_steps(sim, c.steps);
    out.unloaded_stress = mean_wall_stress(specimen);
    // An unload that the servo did not carry out over most of its amplitude is not the cycle the
    // option asks for.
    if (p0 - out.unloaded_stress < 0.5 * c.unload_fraction * p0)
      throw RunError(
          fmt::format("probe: the unload to {:.4g} kPa reached only {:.4g} kPa in {} steps; raise "
                      "probe.conditioning_steps (--conditioning-steps) or the unload fraction",
                      (1.0 - c.unload_fraction) * p0 / 1e3, out.unloaded_stress / 1e3, c.steps));
    sim.drives = servo_all(p0);
    run_steps(sim, c.steps);
    out.reloaded_stress = mean_wall_stress(specimen);
  }
  if (c.rest_friction > 0.0) {
    const double friction = specimen.material.friction;
    specimen.material.friction = c.rest_friction;
    run_steps(sim, c.steps);
    specimen.material.friction = friction;
    out.rested_stress = mean_wall_stress(specimen);
  }
  out.void_ratio_change = specimen.void_ratio() - e_before;
  out.steps = specimen.step - step0;
  return out;
}

} // namespace

void check_conditioning(const ProbeConditioning& c, double friction) {
  if (!(c.unload_fraction >= 0.0 && c.unload_fraction < 0.5))
    throw InputError("probe.unload_reload",
                     fmt::format("must be in [0, 0.5) (a fraction of p0; --unload-reload on the "
                                 "command line), got {}",
                                 c.unload_fraction));
  if (!(c.rest_friction == 0.0 || (c.rest_friction > 0.0 && c.rest_friction < friction)))
    throw InputError("probe.rest_friction",
                     fmt::format("must be in [0, {}) (below the specimen's friction; "
                                 "--rest-friction on the command line), got {}",
                                 friction, c.rest_friction));
  if (c.any() && c.steps < 1)
    throw InputError("probe.conditioning_steps",
                     fmt::format("must be at least 1 (--conditioning-steps on the command line), "
                                 "got {}",
                                 c.steps));
}

DriftRecord::DriftRecord(const Specimen& specimen, int window) : window_(window) {
  for (int a = 0; a < 3; ++a)
    length0_[a] = specimen.boundary_length(a);
}

void DriftRecord::start_hold() {
  holds_.emplace_back();
  if (static_cast<int>(holds_.size()) > window_)
    holds_.erase(holds_.begin());
}

void DriftRecord::add(double time, const Specimen& specimen) {
  Sample sample{time, {}};
  for (int a = 0; a < 3; ++a)
    sample.strain[a] = (length0_[a] - specimen.boundary_length(a)) / length0_[a];
  holds_.back().push_back(sample);
}

std::array<double, 3> DriftRecord::rates() const {
  std::vector<double> t;
  std::array<std::vector<double>, 3> eps;
  for (const auto& samples : holds_)
    for (const Sample& s : samples) {
      t.push_back(s.time);
      for (int a = 0; a < 3; ++a)
        eps[a].push_back(s.strain[a]);
    }
  std::array<double, 3> out;
  for (int a = 0; a < 3; ++a)
    out[a] = slope(t, eps[a]);
  return out;
}

double DriftRecord::rate() const {
  double drift = 0.0;
  for (const double r : rates())
    drift = std::max(drift, std::abs(r));
  return drift;
}

LevelResult fit_shear_probe(const std::vector<ProbePoint>& curve, double gamma_max) {
  std::vector<double> gamma, tau;
  const ProbePoint& start = curve.front();
  for (const auto& p : curve) {
    if (p.gamma - start.gamma > gamma_max * (1 + 1e-12))
      break;
    gamma.push_back(p.gamma - start.gamma);
    tau.push_back(p.shear_stress - start.shear_stress);
  }
  if (gamma.size() < 3)
    throw RunError("probe: fewer than 3 recorded points; lower probe record_interval");
  LevelResult r;
  r.gamma = gamma.back();
  r.g0 = slope(gamma, tau);
  r.g0_secant = tau.back() / gamma.back();
  r.nu0 = r.nu0_secant = std::numeric_limits<double>::quiet_NaN();
  return r;
}

LevelResult fit_probe(const std::vector<ProbePoint>& curve, int axis, double gamma_max) {
  const auto lat = lateral_axes(axis);
  std::vector<double> gamma, half_dsigma, eps1, eps_lat;
  const ProbePoint& start = curve.front();
  for (const auto& p : curve) {
    if (p.gamma > gamma_max * (1 + 1e-12))
      break;
    gamma.push_back(p.gamma - start.gamma);
    half_dsigma.push_back(0.5 * (p.stress[axis] - start.stress[axis]));
    eps1.push_back(p.strain[axis] - start.strain[axis]);
    eps_lat.push_back(
        0.5 * (p.strain[lat[0]] + p.strain[lat[1]] - start.strain[lat[0]] - start.strain[lat[1]]));
  }
  LevelResult r;
  if (gamma.size() < 3)
    throw RunError("probe: fewer than 3 recorded points; lower probe record_interval");
  r.gamma = gamma.back();
  r.g0 = slope(gamma, half_dsigma);
  r.nu0 = -slope(eps1, eps_lat);
  r.g0_secant = half_dsigma.back() / gamma.back();
  r.nu0_secant = -eps_lat.back() / eps1.back();
  return r;
}

ProbeResult run_probe(Specimen& specimen, const ProbeSettings& settings, const RowSink& sink,
                      const std::function<void(const Specimen&)>& on_held) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  ProbeResult result;
  if (settings.shear && !specimen.cell)
    throw InputError("--shear", "a simple-shear probe shears a periodic cell, and this specimen "
                                "is between walls; probe it along an axis (--axis)");
  Simulation sim(specimen, settings.skin, settings.time_step);
  sim.neighbors().adapt_skin();
  sim.servo = settings.servo;
  sim.drives = servo_all(settings.confining_pressure);
  const std::int64_t step0 = specimen.step;
  check_conditioning(settings.conditioning, specimen.material.friction);
  if (settings.conditioning.any())
    result.conditioning = condition(sim, specimen, settings);

  // Creep guard: hold at p0 until the drift is far below the probe's strain rate.
  const double allowed = settings.strain_rate / settings.creep_margin;
  DriftRecord record(specimen, settings.drift_window_holds);
  for (;;) {
    hold(sim, settings.hold_steps, record);
    result.drift_rate = record.rate();
    ++result.holds;
    if (sink) {
      HistoryRow row = history_row(sim, "probe-hold", sim.unbalanced_ratio());
      sink(row);
    }
    if (result.drift_rate <= allowed)
      break;
    if (result.holds > settings.max_holds && settings.probe_creeping) {
      result.crept = true;
      result.drift_rates = record.rates();
      break;
    }
    if (result.holds > settings.max_holds)
      throw RunError(fmt::format(
          "probe: the specimen still creeps at {:.3g} 1/s after {} holds of {} steps at p0, more "
          "than the probe strain rate {:.3g} 1/s / {}; allow more holds (probe.max_holds, "
          "--max-holds), raise the rate (probe.strain_rate_per_s, --strain-rate) or equilibrate "
          "the specimen longer (lower preparation.equilibrium_ratio)",
          result.drift_rate, result.holds, settings.hold_steps, settings.strain_rate,
          settings.creep_margin));
  }
  if (on_held) {
    sim.store_history();
    on_held(specimen);
  }

  // The probe: axial walls at a constant speed each, lateral walls servo-controlled at p0 (in a
  // periodic cell the same drives strain the cell: drive_cell).
  const int axis = settings.axis;
  std::array<double, 3> length0;
  for (int a = 0; a < 3; ++a)
    length0[a] = specimen.boundary_length(a);
  if (settings.shear) {
    // Simple shear: the velocity gradient L_ab, every normal stress held at p0.
    const auto [a, b] = *settings.shear;
    sim.cell_drive.shear(a, b) = settings.strain_rate;
  } else {
    const double speed = 0.5 * settings.strain_rate * length0[axis];
    for (Wall* w : {&specimen.box.lower(axis), &specimen.box.upper(axis)})
      sim.drives[w - specimen.box.walls.data()] = WallDrive{WallMode::velocity, 0.0, speed};
  }
  const double gamma_max =
      *std::max_element(settings.gamma_levels.begin(), settings.gamma_levels.end());
  sim.step(true);
  result.curve.push_back(probe_point(sim, length0, settings));
  result.initial_sliding_fraction = result.curve.back().sliding_fraction;
  for (std::int64_t k = 1;; ++k) {
    stop_if_asked();
    const bool record = k % settings.record_interval == 0;
    sim.step(record);
    if (!record)
      continue;
    result.curve.push_back(probe_point(sim, length0, settings));
    const ProbePoint& p = result.curve.back();
    result.max_sliding_fraction = std::max(result.max_sliding_fraction, p.sliding_fraction);
    if (sink && k % (100 * settings.record_interval) == 0)
      sink(history_row(sim, "probe", p.unbalanced_ratio));
    if (p.gamma >= gamma_max)
      break;
    if (!settings.shear && p.strain[axis] > 1000 * gamma_max)
      throw RunError("probe: gamma does not grow with the axial strain (lateral walls run away?)");
  }
  result.residual_ratio = result.curve.back().unbalanced_ratio;
  std::vector<double> levels = settings.gamma_levels;
  std::sort(levels.begin(), levels.end());
  for (double g : levels)
    result.levels.push_back(settings.shear ? fit_shear_probe(result.curve, g)
                                           : fit_probe(result.curve, axis, g));
  if (result.crept && !settings.shear) {
    const auto lat = lateral_axes(axis);
    const auto& d = result.drift_rates;
    const double creep_gamma_rate = d[axis] - 0.5 * (d[lat[0]] + d[lat[1]]);
    const ProbePoint &first = result.curve.front(), &last = result.curve.back();
    const double probe_gamma_rate = (last.gamma - first.gamma) / (last.time - first.time);
    result.creep_uncertainty = std::abs(creep_gamma_rate / probe_gamma_rate);
  }
  sim.store_history();
  result.steps = specimen.step - step0;
  result.wall_time = std::chrono::duration<double>(clock::now() - start).count();
  return result;
}

} // namespace g0lab
