// One specimen from input to result folder: generate, prepare, measure and write every file
// (specimen, summary.json, history.csv, specimen.vtu, input.json). Used by `g0lab prepare` and
// by the study runner.
#pragma once

#include "g0lab/io/prepare_input.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

namespace g0lab::study {

// With `continue_from` (a finished specimen folder) the specimen there is recompressed to the
// input's confining pressure instead of generating a new one.
nlohmann::json prepare_to_directory(const io::PrepareInput& input, const std::filesystem::path& dir,
                                    const std::string& label,
                                    const std::filesystem::path& continue_from = {});

// Summary of a prepared specimen: state measures plus identification and timing.
nlohmann::json specimen_summary(const Specimen& specimen, const io::PrepareInput& input);

} // namespace g0lab::study
