// The drained triaxial small-strain probe (DESIGN.md section 1): the two axial walls move
// inward at a constant strain rate while the four lateral walls are servo-controlled at p0,
// until gamma = d_eps1 - (d_eps2 + d_eps3)/2 reaches the last strain level. Before it, a hold
// at p0 measures the strain drift (creep) rate, which must be far below the probe's rate.
#pragma once

#include "g0lab/protocol/stage.hpp"

#include <array>
#include <optional>
#include <vector>

namespace g0lab {

// Conditioning of the specimen at p0 before the creep holds, to lift contacts off the Coulomb limit
// where the monotonic compression left them (docs/modelling.md, "Contacts at the Coulomb limit").
// All off by default: the reference protocol probes the specimen as prepared.
struct ProbeConditioning {
  // Unload isotropically to (1 - this) p0, then reload to p0 (each for `steps`); 0: no cycle.
  double unload_fraction = 0.0;
  // Rest at p0 for `steps` with this clump-clump friction (below the probe's), which caps every
  // shear force at it, then switch back to the probe's friction; 0: no such rest.
  double rest_friction = 0.0;
  std::int64_t steps = 20000;

  bool any() const { return unload_fraction > 0.0 || rest_friction > 0.0; }
};

struct ProbeSettings {
  int axis = 2; // 0 = x, 1 = y, 2 = z
  // Set: instead of the triaxial probe along `axis`, simple shear of a periodic cell in which x_a
  // moves with x_b ({a, b}: the engineering shear strain gamma_ab at `strain_rate`), every normal
  // stress held at p0 by the servo; G0 is then d tau_ab / d gamma_ab, and nu0 is not measured.
  std::optional<std::array<int, 2>> shear;
  double strain_rate = 5e-4;              // axial strain rate, 1/s
  std::vector<double> gamma_levels{1e-6}; // stop at the largest; report each
  double confining_pressure = 500e3;      // p0, Pa (lateral servo target)
  double skin = 0.1e-3;   // m, the largest neighbour-list skin (NeighborList::adapt_skin)
  double time_step = 0.0; // s; the preparation's
  ServoSettings servo;
  double creep_margin = 100.0;     // probe rate / drift rate must exceed this
  std::int64_t hold_steps = 10000; // length of one drift measurement
  int max_holds = 10;              // extra equilibration allowed before probing a creeping state
  // A specimen that still creeps after max_holds: probe it, with the creep's share of the answer
  // as its uncertainty (true), or stop with a RunError (false).
  bool probe_creeping = true;
  int drift_window_holds = 4; // the drift is the strain rate over the last holds, up to this
  int record_interval = 10;   // steps between probe.csv rows
  ProbeConditioning conditioning;
};

struct ProbePoint {
  std::int64_t step = 0;
  double time = 0.0;
  std::array<double, 3> strain{}; // compression positive, from wall positions
  std::array<double, 3> stress{}; // wall stresses, Pa
  double gamma = 0.0;
  double shear_stress = 0.0; // simple shear: tau_ab along the imposed shear, Pa
  double sliding_fraction = 0.0;
  double unbalanced_ratio = 0.0;
};

struct LevelResult {
  double gamma = 0.0;
  double g0 = 0.0, nu0 = 0.0;               // least-squares slopes up to this level
  double g0_secant = 0.0, nu0_secant = 0.0; // secant values at this level
};

// What the conditioning did: the mean wall stress at the end of each phase, Pa (0 if not run).
struct ConditioningResult {
  double unloaded_stress = 0.0, reloaded_stress = 0.0, rested_stress = 0.0;
  double void_ratio_change = 0.0; // e after the conditioning minus e before it
  std::int64_t steps = 0;
};

struct ProbeResult {
  std::vector<ProbePoint> curve;
  ConditioningResult conditioning;
  std::vector<LevelResult> levels; // one per gamma level, ascending
  double drift_rate = 0.0; // max over axes of |d eps / dt| over the last holds (a window), 1/s
  int holds = 0;
  // Still creeping after max_holds (drift_rate above strain_rate / creep_margin). The probe's G0
  // is then uncertain by about the creep's gamma rate over the probe's (creep_uncertainty,
  // relative): on the quick study's crept specimens that bounded the probe's departure from the
  // linear solve of the same held state in 7 cases of 8 (docs/modelling.md, "Creep").
  bool crept = false;
  std::array<double, 3> drift_rates{}; // per axis at the last hold, compression positive, 1/s
  double creep_uncertainty = 0.0;
  double initial_sliding_fraction = 0.0;
  double max_sliding_fraction = 0.0;
  double residual_ratio = 0.0; // unbalanced ratio at the end of the probe
  std::int64_t steps = 0;
  double wall_time = 0.0;
};

// The strain record of the creep holds: the three axial strains (from the specimen's lengths,
// between walls or of its periodic cell, at the first hold)
// against time, of the last `window` holds.
class DriftRecord {
public:
  DriftRecord(const Specimen& specimen, int window);
  void start_hold();
  void add(double time, const Specimen& specimen);
  // The largest strain-rate magnitude over the three axes: the least-squares slope of strain
  // against time over the window. One hold of 10,000 steps is about 3.5 ms; over so short a
  // baseline the servo's jitter of the walls (a few 1e-9 in strain) reads as a rate of order
  // 1e-7 to 1e-6 1/s whatever the specimen does, so the window takes up to `window` holds. Over
  // a creep that slows down, the longer window averages the faster earlier rates: it errs on
  // the side of the guard.
  double rate() const;
  // The signed slopes per axis (compression positive), 1/s.
  std::array<double, 3> rates() const;

private:
  struct Sample {
    double time;
    std::array<double, 3> strain;
  };
  int window_;
  std::array<double, 3> length0_;
  std::vector<std::vector<Sample>> holds_;
};

// Throws InputError, naming the key, for a conditioning that cannot run on a specimen of this
// clump-clump friction.
void check_conditioning(const ProbeConditioning& conditioning, double friction);

// Runs the conditioning (if any), the hold and the probe on `specimen` (changed in place). Throws
// InputError for a conditioning it cannot run (a rest friction not below the specimen's). When the
// drift has not fallen below strain_rate / creep_margin after max_holds holds, the probe runs and
// says so (ProbeResult::crept), or throws RunError without probe_creeping. `on_held`
// gets the specimen (contact history stored) once the holds end: the state the probe starts
// from, which a linear solve must use to measure what the probe measures (the holds let a
// creeping specimen change).
ProbeResult run_probe(Specimen& specimen, const ProbeSettings& settings, const RowSink& sink,
                      const std::function<void(const Specimen&)>& on_held = {});

// Least-squares G0 and nu0 over the probe points with gamma <= gamma_max, and the secant values
// at the last such point.
LevelResult fit_probe(const std::vector<ProbePoint>& curve, int axis, double gamma_max);
// The same for a simple-shear probe: G0 the least-squares slope of tau against gamma, nu0 NaN.
LevelResult fit_shear_probe(const std::vector<ProbePoint>& curve, double gamma_max);

} // namespace g0lab
