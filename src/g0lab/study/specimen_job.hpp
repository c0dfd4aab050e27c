// One specimen from input to result folder: generate, prepare, measure and write every file
// (specimen, summary.json, history.csv, specimen.vtu, cell.vtu if periodic, input.json). Used by
// `g0lab prepare` and by the study runner.
#pragma once

#include "g0lab/core/reporter.hpp"
#include "g0lab/io/prepare_input.hpp"
#include "g0lab/report/preparation_report.hpp"

#include <filesystem>
#include <string>

namespace g0lab::study {

// Seconds of wall time between checkpoints of a preparation: a kill loses at most this much.
inline constexpr double default_checkpoint_interval_s = 300.0;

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
