// `g0lab study`: runs every specimen of a study plan (resumably), collects the results, fits
// and figures, and writes the report. `g0lab report` rebuilds the last three from results.json.
#pragma once

#include "g0lab/study/specimen_job.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace g0lab::study {

struct StudyRunOptions {
  // Only these series of the study (see select_series); empty: all of them.
  std::vector<std::string> series;
  // Preparations save a checkpoint this often (see prepare_to_directory).
  double checkpoint_interval_s = default_checkpoint_interval_s;
  // Run this chain of the plan alone, with every thread on it, and write no results: one task of
  // a cluster job array (see study/slurm_submit.hpp). Chains are numbered as in plan.json.
  std::optional<int> chain;
  // Run nothing: results, summary, claims, figures and report from the specimen folders, as the
  // dependent job of a cluster submission does.
  bool collect_only = false;
};

// Runs the specimens of a study (resumably), then collects results.json, results.csv,
// summary.csv, fits, figures and the report. Returns the number of specimens that failed (or, in
// collect_only, that failed or are not finished); their errors are in results.json. A specimen
// that fails leaves failed.json (its message) in its folder until a later run of it starts.
int run_study(const std::string& study_file, const std::filesystem::path& out,
              const StudyRunOptions& options = {});

// Fits, figures, report.md and report.html from out/results.json.
void build_report(const std::filesystem::path& out);

} // namespace g0lab::study
