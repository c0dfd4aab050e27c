// A dynamic probe of a prepared specimen, as probe.json records it (io/measurement_files).
// Assembled by `probe` (study/measure_jobs) from protocol/probe's result, the microstructure of
// the states and the checks its options ask for (study::ProbeOptions).
#pragma once

#include "g0lab/analysis/microstructure.hpp"
#include "g0lab/protocol/probe.hpp"

#include <optional>

namespace g0lab {

// The probe repeated at half the rate (ProbeOptions::check_rate).
struct RateCheck {
  LevelResult half_rate;
  double relative_change = 0.0; // of G0
  bool quasi_static = true;     // relative_change within ProbeOptions::rate_tolerance
};

struct ProbeReport {
  ProbeSettings settings; // as run: the options and what the preparation fixed (p0, time step)
  ProbeResult result;
  Microstructure prepared;
  // The held state the probe started from (and the linear solve measures): a conditioning
  // changes the packing, so it goes beside the prepared one.
  std::optional<Microstructure> start;
  // |secant / least-squares G0 - 1| at the last level: a response that leaves the small-strain
  // range (many contacts sliding, a collapsing fabric) shows there, whatever gamma says.
  double linearity_deviation = 0.0;
  bool small_strain = true; // linearity_deviation within ProbeOptions::linearity_tolerance
  std::optional<RateCheck> rate_check;
  int threads = 1;

  const LevelResult& answer() const { return result.levels.back(); }
};

} // namespace g0lab
