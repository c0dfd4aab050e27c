// A prepared specimen, as summary.json records it (io/preparation_file). Assembled by the
// specimen job (study/specimen_job) from the preparation's result and the stored state.
#pragma once

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/protocol/preparation.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace g0lab {

struct PreparationReport {
  StateMeasures state; // of the specimen as stored
  std::size_t clumps = 0, subspheres = 0;
  double aspect_ratio = 1.0;
  std::string template_name;
  double friction_prep = 0.0, friction = 0.0; // compressed with, and stored with (the probe's)
  double confining_pressure = 0.0;            // Pa
  std::uint64_t seed = 1;
  std::optional<double> deposition_angle; // rad; none: random orientations
  int threads = 1;
  PreparationMethod method = PreparationMethod::servo;
  PreparationResult result;   // the stages, their steps, the time step
  double wall_time_s = 0.0;   // including the runs before a resume
  std::string continued_from; // the specimen folder recompressed; empty: generated
  int resumes = 0;            // > 0: resumed from a checkpoint this many times
};

} // namespace g0lab
