// `g0lab submit STUDY -o DIR`: the study as Slurm jobs (study/slurm_submit.hpp).
#include "command.hpp"

#include "g0lab/study/slurm_submit.hpp"

#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command submit_command(CLI::App& app) {
  struct Options {
    std::string file, dir;
    study::SubmitOptions submit;
  };
  auto o = std::make_shared<Options>();
  auto& s = o->submit;
  auto* sub = app.add_subcommand(
      "submit", "Submit a study to Slurm: a job array of its chains, then a job that collects");
  sub->add_option("STUDY", o->file, "study TOML file")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", o->dir, "result folder on a file system the nodes share")
      ->required();
  sub->add_option("--series", s.series, "submit only these series")->delimiter(',');
  sub->add_option("--partition", s.partition, "sbatch --partition");
  sub->add_option("--time", s.time,
                  "sbatch --time of each task, e.g. 2:00:00 (a task that reaches it resumes from "
                  "its checkpoint when resubmitted)");
  sub->add_option("--account", s.account, "sbatch --account");
  sub->add_option("--cpus-per-task", s.cpus_per_task, "threads of each task (default 1)")
      ->check(CLI::Range(1, 1024));
  sub->add_option("--max-parallel", s.max_parallel,
                  "at most this many tasks at once (the array's %; default: no limit)")
      ->check(CLI::Range(0, 100000));
  sub->add_option("--sbatch-arg", s.sbatch_args,
                  "a further sbatch option for both jobs, e.g. --sbatch-arg=--mem=4G (repeatable)");
  sub->add_option("--checkpoint-interval", s.checkpoint_interval_s,
                  "seconds between checkpoints of a preparation (default 300)")
      ->check(CLI::Range(0.0, 1e9));
  sub->add_flag("--dry-run", s.dry_run,
                "write DIR/slurm/chains.sbatch and collect.sbatch, submit nothing");
  return {sub, [o] {
            const auto r = study::submit_study(o->file, o->dir, o->submit);
            if (o->submit.dry_run)
              fmt::print("wrote {} ({} tasks) and {}; submit with\n  sbatch {}\n  sbatch "
                         "--dependency=afterany:<array job id> {}\n",
                         r.chains_script.string(), r.tasks, r.collect_script.string(),
                         r.chains_script.string(), r.collect_script.string());
            else
              fmt::print("submitted job array {} ({} tasks) and job {} (collects the results once "
                         "they have run); `g0lab status {}` shows progress\n",
                         r.array_job, r.tasks, r.collect_job, o->dir);
            return 0;
          }};
}

} // namespace g0lab::cli
