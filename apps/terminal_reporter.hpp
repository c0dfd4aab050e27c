// The command line's Reporter: a progress line on stderr for a running stage (a terminal only),
// warnings on stderr, and for a study one stdout line per specimen with the ETA.
#pragma once

#include "g0lab/study/study_runner.hpp"

#include <mutex>
#include <string>

namespace g0lab::cli {

class TerminalReporter final : public study::StudyReporter {
public:
  // show_stages: the progress line of a running stage (off in a study, whose workers run in
  // parallel); it is shown only when stderr is a terminal.
  explicit TerminalReporter(bool show_stages);
  void stage_row(const std::string& task, const HistoryRow& row) override;
  void task_done(const std::string& task) override;
  void warning(const std::string& text) override;
  void study_started(const study::StudyStart& start) override;
  void specimen_finished(const study::SpecimenFinished& finished) override;
  // The study's last line: what ran, how long, what failed, where the report is.
  static void print_outcome(const study::StudyOutcome& outcome);

private:
  bool stage_line_;
  std::mutex mutex_; // workers report at once
};

} // namespace g0lab::cli
