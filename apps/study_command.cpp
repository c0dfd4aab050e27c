// `g0lab study STUDY -o DIR`: a whole study, or one chain of it, or only its collection.
#include "command.hpp"
#include "terminal_reporter.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/study/study_runner.hpp"

#include <memory>
#include <optional>

namespace g0lab::cli {

Command study_command(CLI::App& app, int& threads) {
  struct Options {
    double progress_interval = default_progress_interval_s;
    std::string file, dir;
    study::StudyRunOptions run;
  };
  auto o = std::make_shared<Options>();
  auto* sub =
      app.add_subcommand("study", "Run a whole study: specimens, probes, fits, figures, report");
  sub->add_option("STUDY", o->file, "study TOML file")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", o->dir, "result folder (rerun to resume)")->required();
  sub->add_option("--series", o->run.series,
                  "run only these series (by name; the rest can follow later in the same folder)")
      ->delimiter(',');
  sub->add_option("--chain", o->run.chain,
                  "run only chain K of the plan (numbered as in DIR/plan.json), with every "
                  "thread, and write no results: one task of a cluster job array");
  sub->add_flag("--collect", o->run.collect_only,
                "run nothing: results, fits, figures and report from the specimen folders");
  add_checkpoint_option(*sub, o->run.checkpoint_interval_s);
  add_progress_option(*sub, o->progress_interval);
  add_threads_option(*sub, threads);
  return {sub, [o] {
            if (o->run.chain && o->run.collect_only)
              throw InputError("--collect", "runs nothing; it cannot be given with --chain");
            TerminalReporter reporter(false, o->progress_interval);
            const study::StudyOutcome outcome = study::run_study(o->file, o->dir, o->run, reporter);
            TerminalReporter::print_outcome(outcome);
            return outcome.failed == 0 ? 0 : exit_run_failed;
          }};
}

} // namespace g0lab::cli
