// What a long run tells its user while it goes. The library calls a Reporter and never prints;
// the command line implements it (apps/terminal_reporter.hpp). Study workers call it from
// several threads at once.
#pragma once

#include <string>

namespace g0lab {

struct HistoryRow; // protocol/stage.hpp

class Reporter {
public:
  virtual ~Reporter() = default;
  // The latest history row of a running stage of `task` ("prepare", "probe z").
  virtual void stage_row(const std::string& task, const HistoryRow& row) = 0;
  // The stages of `task` are over.
  virtual void task_done(const std::string& task) = 0;
  // Something the user should know about an answer or a file (one sentence, no prefix).
  virtual void warning(const std::string& text) = 0;
};

// Tells nobody: for callers that want the files and return values alone (tests, benchmarks).
class SilentReporter final : public Reporter {
public:
  void stage_row(const std::string&, const HistoryRow&) override {}
  void task_done(const std::string&) override {}
  void warning(const std::string&) override {}
};

} // namespace g0lab
