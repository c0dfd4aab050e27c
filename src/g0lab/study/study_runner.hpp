// `g0lab study`: runs every specimen of a study plan (resumably), collects the results, fits
// and figures, and writes the report. `g0lab report` rebuilds the last three from results.json.
#pragma once

#include "g0lab/core/reporter.hpp"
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

// A study about to run its specimens.
struct StudyStart {
  std::string name;
  int specimens = 0, chains = 0;
  std::optional<int> chain;     // the one chain a cluster task runs (StudyRunOptions::chain)
  int workers = 1, threads = 1; // threads per worker
  std::filesystem::path out;
};

// One specimen of a running study done (prepared and measured) or failed.
struct SpecimenFinished {
  int done = 0, total = 0; // specimens of this run
  std::string id;
  std::string error; // empty: done
  double seconds = 0.0, elapsed_s = 0.0, eta_s = 0.0;
};

// A study's reporter: its specimens' stages and warnings (study workers run in parallel, so a
// reporter may ignore the stages), and the study's own progress.
class StudyReporter : public Reporter {
public:
  virtual void study_started(const StudyStart& start) = 0;
  virtual void specimen_finished(const SpecimenFinished& finished) = 0;
};

class SilentStudyReporter final : public StudyReporter {
public:
  void stage_row(const std::string&, const HistoryRow&) override {}
  void task_done(const std::string&) override {}
  void warning(const std::string&) override {}
  void study_started(const StudyStart&) override {}
  void specimen_finished(const SpecimenFinished&) override {}
};

struct StudyOutcome {
  std::string name;
  int specimens = 0; // of the plan run (its selected series or chain)
  int failed = 0;    // collect_only: failed or not finished
  bool collected_only = false;
  bool results_written = true; // false for one chain, which writes no results
  double wall_time_s = 0.0;
  std::filesystem::path report; // report.html
};

// Runs the specimens of a study (resumably), then collects results.json, results.csv,
// summary.csv, fits, figures and the report. Counts the specimens that failed (or, in
// collect_only, that failed or are not finished); their errors are in results.json. A specimen
// that fails leaves failed.json (its message) in its folder until a later run of it starts.
StudyOutcome run_study(const std::string& study_file, const std::filesystem::path& out,
                       const StudyRunOptions& options, StudyReporter& reporter);

// Fits, figures, report.md and report.html from out/results.json.
void build_report(const std::filesystem::path& out);

} // namespace g0lab::study
