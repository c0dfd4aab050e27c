#include "terminal_reporter.hpp"

#include "g0lab/core/parallel.hpp"
#include "g0lab/protocol/stage.hpp"

#include <cstdio>
#include <ctime>
#include <fmt/format.h>
#include <unistd.h>

namespace g0lab::cli {

namespace {

double mean_stress_kpa(const HistoryRow& row) {
  return (row.wall_stress[0] + row.wall_stress[1] + row.wall_stress[2]) / 3e3;
}

} // namespace

TerminalReporter::TerminalReporter(bool show_stages, double progress_interval_s)
    : terminal_(::isatty(::fileno(stderr)) != 0), stage_line_(show_stages && terminal_),
      progress_interval_s_(progress_interval_s) {}

void TerminalReporter::stage_row(const std::string& task, const HistoryRow& row) {
  if (!terminal_) {
    log_line(task, row);
    return;
  }
  if (!stage_line_)
    return;
  const double p = mean_stress_kpa(row);
  const std::lock_guard lock(mutex_);
  std::fprintf(stderr,
               "\r\033[K%s %-16s step %9lld  p %9.2f kPa  e %.4f  ratio %.2e  %6.0f steps/s",
               task.c_str(), row.stage.c_str(), static_cast<long long>(row.step), p, row.void_ratio,
               row.unbalanced_ratio, row.steps_per_second);
  std::fflush(stderr);
}

void TerminalReporter::log_line(const std::string& task, const HistoryRow& row) {
  const double now = wall_clock_seconds();
  const std::lock_guard lock(mutex_);
  Logged& last = logged_[task];
  if (row.stage == last.stage && now - last.at < progress_interval_s_)
    return;
  last = {row.stage, now};
  const std::time_t clock = std::time(nullptr);
  std::tm local{};
  ::localtime_r(&clock, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", &local);
  std::fprintf(stderr, "%s %s: %s step %lld, p %.2f kPa, e %.4f, ratio %.2e, %.0f steps/s\n", stamp,
               task.c_str(), row.stage.c_str(), static_cast<long long>(row.step),
               mean_stress_kpa(row), row.void_ratio, row.unbalanced_ratio, row.steps_per_second);
  std::fflush(stderr);
}

void TerminalReporter::task_done(const std::string& task) {
  const std::lock_guard lock(mutex_);
  logged_.erase(task);
  if (stage_line_)
    std::fprintf(stderr, "\n");
}

void TerminalReporter::warning(const std::string& text) {
  const std::lock_guard lock(mutex_);
  std::fprintf(stderr, "g0lab: warning: %s\n", text.c_str());
}

void TerminalReporter::study_started(const study::StudyStart& s) {
  const std::lock_guard lock(mutex_);
  if (s.chain)
    fmt::print("study '{}': chain {} of {} ({} specimens), {} thread(s) -> {}\n", s.name, *s.chain,
               s.chains, s.specimens, s.threads, s.out.string());
  else
    fmt::print("study '{}': {} specimens in {} chains, {} worker(s) x {} thread(s) -> {}\n", s.name,
               s.specimens, s.chains, s.workers, s.threads, s.out.string());
  std::fflush(stdout);
}

void TerminalReporter::specimen_finished(const study::SpecimenFinished& f) {
  const std::lock_guard lock(mutex_);
  fmt::print("[{}/{}] {} {} in {:.1f} s (elapsed {:.0f} s, ETA {:.0f} s)\n", f.done, f.total, f.id,
             f.error.empty() ? "done" : "FAILED: " + f.error, f.seconds, f.elapsed_s, f.eta_s);
  std::fflush(stdout);
}

void TerminalReporter::print_outcome(const study::StudyOutcome& o) {
  if (!o.results_written)
    return;
  fmt::print("study '{}' {} in {:.0f} s: {} specimens, {} {}; report: {}\n", o.name,
             o.collected_only ? "collected" : "finished", o.wall_time_s, o.specimens, o.failed,
             o.collected_only ? "failed or not finished" : "failed", o.report.string());
}

} // namespace g0lab::cli
