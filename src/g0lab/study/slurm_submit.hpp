// `g0lab submit`: a study on a Slurm cluster. The plan's chains become one job array (task K
// runs `g0lab study STUDY -o DIR --chain K`), and a job that depends on it (afterany) collects
// the results, fits, figures and report. Tasks write only into their own chain's specimen
// folders, atomically, in the same result store as a local `g0lab study`, so a resubmission or a
// local run afterwards skips what is finished and resumes what is checkpointed.
#pragma once

#include "g0lab/study/specimen_job.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace g0lab::study {

struct SubmitOptions {
  std::vector<std::string> series;      // as `g0lab study --series`
  std::string partition, time, account; // sbatch's; empty: the cluster's default
  int cpus_per_task = 1;                // the threads of each task
  int max_parallel = 0;                 // the array's % throttle; 0: none
  std::vector<std::string> sbatch_args; // further #SBATCH lines, e.g. "--mem=4G"
  double checkpoint_interval_s = default_checkpoint_interval_s;
  bool dry_run = false; // write DIR/slurm/*.sbatch, submit nothing
};

struct Submission {
  std::filesystem::path chains_script, collect_script;
  int tasks = 0;
  std::string array_job, collect_job; // empty for a dry run
};

// Uses only sbatch features of Slurm 22.05 and later: --array with %, --parsable, --dependency.
// Throws RunError when sbatch is missing or refuses a script (with its message).
Submission submit_study(const std::string& study_file, const std::filesystem::path& out,
                        const SubmitOptions& options);

} // namespace g0lab::study
