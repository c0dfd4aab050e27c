// The command line's Reporter: progress of a running stage on stderr (on a terminal one updating
// line; in a file or a job's log a plain line at a steady interval), warnings on stderr, and for
// a study one stdout line per specimen with the ETA.
#pragma once

#include "g0lab/study/study_runner.hpp"

#include <map>
#include <mutex>
#include <string>

namespace g0lab::cli {

class TerminalReporter final : public study::StudyReporter {
public:
  // show_stages: the updating line of a running stage on a terminal (off in a study, whose
  // workers run in parallel). Where stderr is not a terminal, each task's stage prints a plain
  // line when it starts and then every progress_interval_s, so that a log shows work going on.
  TerminalReporter(bool show_stages, double progress_interval_s);
  void stage_row(const std::string& task, const HistoryRow& row) override;
  void task_done(const std::string& task) override;
  void warning(const std::string& text) override;
  void study_started(const study::StudyStart& start) override;
  void specimen_finished(const study::SpecimenFinished& finished) override;
  // The study's last line: what ran, how long, what failed, where the report is.
  static void print_outcome(const study::StudyOutcome& outcome);

private:
  void log_line(const std::string& task, const HistoryRow& row);

  bool terminal_;
  bool stage_line_;
  double progress_interval_s_;
  struct Logged {
    std::string stage;
    double at = 0.0; // steady-clock seconds of its last line
  };
  std::map<std::string, Logged> logged_; // per running task
  std::mutex mutex_;                     // workers report at once
};

} // namespace g0lab::cli
