// `g0lab study`: runs every specimen of a study plan (resumably), collects the results, fits
// and figures, and writes the report. `g0lab report` rebuilds the last three from results.json.
#pragma once

#include "g0lab/study/specimen_job.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace g0lab::study {

// Returns the number of specimens that failed (their errors are in results.json). A non-empty
// `series` runs only those series of the study (see select_series). Preparations save a
// checkpoint every checkpoint_interval_s (see prepare_to_directory).
int run_study(const std::string& study_file, const std::filesystem::path& out,
              const std::vector<std::string>& series = {},
              double checkpoint_interval_s = default_checkpoint_interval_s);

// Fits, figures, report.md and report.html from out/results.json.
void build_report(const std::filesystem::path& out);

} // namespace g0lab::study
