// One specimen from input to result folder: generate, prepare, measure and write every file
// (specimen, summary.json, history.csv, specimen.vtu, input.json). Used by `g0lab prepare` and
// by the study runner.
#pragma once

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/reporter.hpp"
#include "g0lab/io/prepare_input.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace g0lab::study {

// Seconds of wall time between checkpoints of a preparation: a kill loses at most this much.
inline constexpr double default_checkpoint_interval_s = 300.0;

// A prepared specimen, as summary.json records it.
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

// With `continue_from` (a finished specimen folder) the specimen there is recompressed to the
// input's confining pressure instead of generating a new one. The preparation saves a
// checkpoint in DIR/checkpoint every checkpoint_interval_s of wall time; a killed run called
// again with the same input and starting folder resumes from it (bit for bit with the same
// thread count) and loses at most that interval. The checkpoint is deleted once DIR is finished.
// The stages report to `reporter` as task `label`.
PreparationReport
prepare_to_directory(const io::PrepareInput& input, const std::filesystem::path& dir,
                     const std::string& label, Reporter& reporter,
                     const std::filesystem::path& continue_from = {},
                     double checkpoint_interval_s = default_checkpoint_interval_s);

} // namespace g0lab::study
