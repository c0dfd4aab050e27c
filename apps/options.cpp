#include "command.hpp"

namespace g0lab::cli {

void add_threads_option(CLI::App& app, int& threads) {
  app.add_option("--threads", threads,
                 "threads (OpenMP, and OpenBLAS in the linear solve; default: all cores)")
      ->check(CLI::Range(1, 4096));
}

void add_checkpoint_option(CLI::App& app, double& interval_s) {
  app.add_option("--checkpoint-interval", interval_s,
                 "seconds between checkpoints of a preparation; a killed run resumes from the last "
                 "one (default 300)")
      ->check(CLI::Range(0.0, 1e9));
}

void add_progress_option(CLI::App& app, double& interval_s) {
  app.add_option("--progress-interval", interval_s,
                 "seconds between the progress lines of a running stage where the output is not a "
                 "terminal, as in a job's log (default 30)")
      ->check(CLI::Range(0.0, 1e9));
}

} // namespace g0lab::cli
