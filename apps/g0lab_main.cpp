// The g0lab command line: one subcommand per stage of the pipeline.
#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/io/toml_reader.hpp"
#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/protocol/pour_benchmark.hpp"
#include "g0lab/study/measure_jobs.hpp"
#include "g0lab/study/slurm_submit.hpp"
#include "g0lab/study/specimen_job.hpp"
#include "g0lab/study/study_runner.hpp"
#include "g0lab/study/study_status.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <malloc.h>
#include <nlohmann/json.hpp>
#include <optional>

namespace {

// Exit codes (README, "Exit codes"): 0 done, 2 bad input or usage, 3 a run that failed (a
// study with failed specimens among them), 4 a file that cannot be read, written or trusted.
constexpr int exit_bad_input = 2;
constexpr int exit_run_failed = 3;
constexpr int exit_file_error = 4;

void set_threads(int threads) {
  if (threads > 0)
    g0lab::set_thread_count(threads);
}

} // namespace

int main(int argc, char** argv) {
  // The linear solve's GMRES takes and frees blocks of a few MB per iteration; above glibc's
  // default mmap threshold each one came fresh from the kernel, a page fault per page (2.7 s of
  // system time on one loose AR 2.5 path). Served from the heap and kept there, they are reused.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"g0lab: small-strain stiffness of granular specimens by DEM"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("--threads", threads,
                 "threads (OpenMP, and OpenBLAS in the linear solve; default: all cores)")
      ->check(CLI::Range(1, 4096));

  std::string prepare_file, prepare_dir;
  auto* prepare = app.add_subcommand("prepare", "Generate and isotropically compress one specimen");
  prepare->add_option("SPECIMEN", prepare_file, "specimen TOML file")
      ->required()
      ->check(CLI::ExistingFile);
  prepare->add_option("-o,--output", prepare_dir, "result folder (rerun to resume)")->required();
  double checkpoint_interval = g0lab::study::default_checkpoint_interval_s;

  std::string probe_dir, probe_axis = "z";
  g0lab::study::ProbeOptions probe_options;
  auto* probe =
      app.add_subcommand("probe", "Drained triaxial small-strain probe of a prepared specimen");
  probe->add_option("DIR", probe_dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);
  probe->add_option("--axis", probe_axis, "probe axis")->check(CLI::IsMember({"x", "y", "z"}));
  probe
      ->add_option("--strain-rate", probe_options.strain_rate,
                   "axial strain rate, 1/s (default 5e-4)")
      ->check(CLI::Range(1e-9, 1.0));
  probe
      ->add_option("--gamma", probe_options.gamma_levels,
                   "shear strain level(s) to reach (default 1e-6)")
      ->delimiter(',')
      ->check(CLI::Range(1e-9, 1e-2));
  probe->add_flag("--check-rate", probe_options.check_rate,
                  "repeat at half the rate and compare G0");
  probe
      ->add_option("--max-holds", probe_options.max_holds,
                   "creep holds of 10000 steps allowed before giving up (default 10)")
      ->check(CLI::Range(1, 10000));
  probe
      ->add_option("--unload-reload", probe_options.conditioning.unload_fraction,
                   "before the holds, unload isotropically to (1 - F) p0 and reload (default 0: "
                   "none)")
      ->check(CLI::Range(0.0, 0.49));
  probe
      ->add_option("--rest-friction", probe_options.conditioning.rest_friction,
                   "before the holds, rest at p0 with this friction, then the probe's (default "
                   "0: none)")
      ->check(CLI::Range(0.0, 10.0));
  probe
      ->add_option("--conditioning-steps", probe_options.conditioning.steps,
                   "steps of each conditioning phase (default 20000)")
      ->check(CLI::Range(1, 100000000));

  std::string analyse_dir;
  auto* analyse =
      app.add_subcommand("analyse", "Microstructure of a prepared specimen (analysis.json)");
  analyse->add_option("DIR", analyse_dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);

  std::string stiffness_dir;
  g0lab::linear::StiffnessOptions stiffness_options;
  auto* stiffness =
      app.add_subcommand("stiffness", "Linear-response G0 and moduli in one sparse solve");
  stiffness->add_option("DIR", stiffness_dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);
  stiffness->add_flag("--prestress", stiffness_options.prestress,
                      "add the geometric stiffness of the contact forces to the tangents (the "
                      "followed path always has it) and report how much it changes G0");
  stiffness
      ->add_option("--strain", stiffness_options.strain, "axial strain of the solve (default 1e-6)")
      ->check(CLI::Range(1e-12, 1e-3));
  stiffness
      ->add_option("--path-steps", stiffness_options.path_steps,
                   "increments in which the triaxial probe is followed (default 5; 0: the "
                   "tangent at vanishing strain only)")
      ->check(CLI::Range(0, 1000));
  std::vector<std::string> stiffness_axes;
  stiffness
      ->add_option("--axes", stiffness_axes,
                   "triaxial probe axes, the first one reported on top (default z,x,y)")
      ->delimiter(',')
      ->check(CLI::IsMember({"x", "y", "z"}));

  std::string study_file, study_dir;
  auto* study =
      app.add_subcommand("study", "Run a whole study: specimens, probes, fits, figures, report");
  study->add_option("STUDY", study_file, "study TOML file")->required()->check(CLI::ExistingFile);
  study->add_option("-o,--output", study_dir, "result folder (rerun to resume)")->required();
  std::vector<std::string> study_series;
  study
      ->add_option("--series", study_series,
                   "run only these series (by name; the rest can follow later in the same folder)")
      ->delimiter(',');

  std::optional<int> study_chain;
  study->add_option("--chain", study_chain,
                    "run only chain K of the plan (numbered as in DIR/plan.json), with every "
                    "thread, and write no results: one task of a cluster job array");
  bool study_collect = false;
  study->add_flag("--collect", study_collect,
                  "run nothing: results, fits, figures and report from the specimen folders");

  g0lab::study::SubmitOptions submit_options;
  std::string submit_file, submit_dir;
  auto* submit = app.add_subcommand(
      "submit", "Submit a study to Slurm: a job array of its chains, then a job that collects");
  submit->add_option("STUDY", submit_file, "study TOML file")->required()->check(CLI::ExistingFile);
  submit->add_option("-o,--output", submit_dir, "result folder on a file system the nodes share")
      ->required();
  submit->add_option("--series", submit_options.series, "submit only these series")->delimiter(',');
  submit->add_option("--partition", submit_options.partition, "sbatch --partition");
  submit->add_option("--time", submit_options.time,
                     "sbatch --time of each task, e.g. 2:00:00 (a task that reaches it resumes "
                     "from its checkpoint when resubmitted)");
  submit->add_option("--account", submit_options.account, "sbatch --account");
  submit
      ->add_option("--cpus-per-task", submit_options.cpus_per_task,
                   "threads of each task (default 1)")
      ->check(CLI::Range(1, 1024));
  submit
      ->add_option("--max-parallel", submit_options.max_parallel,
                   "at most this many tasks at once (the array's %; default: no limit)")
      ->check(CLI::Range(0, 100000));
  submit->add_option("--sbatch-arg", submit_options.sbatch_args,
                     "a further sbatch option for both jobs, e.g. --sbatch-arg=--mem=4G "
                     "(repeatable)");
  submit
      ->add_option("--checkpoint-interval", submit_options.checkpoint_interval_s,
                   "seconds between checkpoints of a preparation (default 300)")
      ->check(CLI::Range(0.0, 1e9));
  submit->add_flag("--dry-run", submit_options.dry_run,
                   "write DIR/slurm/chains.sbatch and collect.sbatch, submit nothing");

  std::string status_dir;
  bool status_as_json = false;
  auto* status = app.add_subcommand(
      "status", "How far a study is: finished, checkpointed, failed, not started");
  status->add_option("DIR", status_dir, "study result folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  status->add_flag("--json", status_as_json, "print it as JSON");

  std::string report_dir;
  auto* report = app.add_subcommand("report", "Rebuild fits, figures and report from results.json");
  report->add_option("DIR", report_dir, "study result folder")
      ->required()
      ->check(CLI::ExistingDirectory);

  std::string bench_case;
  std::int64_t settle_steps = 90000, timed_steps = 10000;
  double settle_energy = 2e-4;
  std::vector<int> bench_threads;
  auto* bench =
      app.add_subcommand("bench", "Run a throughput case of shared/bench (one JSON line)");
  bench->add_option("CASE", bench_case, "pour-spheres | pour-clumps-ar1.5")->required();
  bench->add_option("--settle-steps", settle_steps, "least steps before timing (default 90000)");
  bench->add_option("--settle-energy", settle_energy,
                    "then settle until the kinetic energy is below this, J (default 2e-4, the "
                    "peer's after its settle)");
  bench->add_option("--timed-steps", timed_steps, "timed steps (default 10000)");
  bench
      ->add_option("--timed-threads", bench_threads,
                   "time the same settled packing with each of these thread counts (e.g. 1,2)")
      ->delimiter(',');
  std::string settled_file, save_settled_file;
  bench
      ->add_option("--settled", settled_file,
                   "time this packing (saved by --save-settled) instead of pouring one: builds "
                   "compared side by side skip the settle")
      ->check(CLI::ExistingFile);
  bench->add_option("--save-settled", save_settled_file,
                    "after settling, save the packing to this file");
  for (auto* sub : {prepare, study})
    sub->add_option("--checkpoint-interval", checkpoint_interval,
                    "seconds between checkpoints of a preparation; a killed run resumes from "
                    "the last one (default 300)")
        ->check(CLI::Range(0.0, 1e9));
  for (auto* sub : {prepare, probe, analyse, stiffness, study, bench})
    sub->add_option("--threads", threads,
                    "threads (OpenMP, and OpenBLAS in the linear solve; default: all cores)")
        ->check(CLI::Range(1, 4096));

  // CLI11 answers an unknown command with "A subcommand is required"; name it instead.
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--threads") {
      ++i; // its value
      continue;
    }
    if (word.starts_with("-"))
      continue;
    std::vector<std::string> names;
    for (const auto* sub : app.get_subcommands({}))
      names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), word) == names.end()) {
      std::fprintf(stderr, "g0lab: unknown command '%s' (commands: %s); see g0lab --help\n",
                   word.c_str(), fmt::format("{}", fmt::join(names, ", ")).c_str());
      return exit_bad_input;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a usage error exits 2 like any bad input.
    return app.exit(e) == 0 ? 0 : exit_bad_input;
  }
  set_threads(threads);
  try {
    if (*prepare) {
      const auto input = g0lab::io::read_specimen_file(prepare_file);
      const auto summary = g0lab::study::prepare_to_directory(input, prepare_dir, "prepare", {},
                                                              checkpoint_interval);
      fmt::print(
          "prepared {} clumps: e0 {:.4f}, p {:.1f} kPa, CN-particle {:.3f}, CN-sphere {:.3f}, "
          "{} steps in {:.1f} s -> {}\n",
          summary["clumps"].get<int>(), summary["e0"].get<double>(),
          summary["p_mean_kPa"].get<double>(), summary["cn_particle"].get<double>(),
          summary["cn_sphere"].get<double>(), summary["steps"].get<long>(),
          summary["wall_time_s"].get<double>(), prepare_dir);
      if (summary.contains("resumed_from_checkpoint"))
        fmt::print("(resumed from its checkpoint; the wall time includes the runs before)\n");
    } else if (*probe) {
      probe_options.axis = g0lab::axis_index(probe_axis);
      const auto j = g0lab::study::probe_directory(probe_dir, probe_options);
      fmt::print(
          "probe {}: G0 {:.2f} MPa (secant {:.2f}), nu0 {:.4f}, gamma {:.3g}, sliding {:.4f}, "
          "drift {:.3g} 1/s, {} steps in {:.1f} s\n",
          probe_axis, j["G0_MPa"].get<double>(), j["G0_secant_MPa"].get<double>(),
          j["nu0"].get<double>(), j["gamma_final"].get<double>(),
          j["sliding_fraction"].get<double>(), j["drift_rate"].get<double>(),
          j["steps"].get<long>(), j["wall_time_s"].get<double>());
      if (j.contains("mobilised_friction_start")) {
        const auto& m = j["mobilised_friction_start"];
        fmt::print("at the probe's start {:.1f} % of the contacts were within 1 % of the Coulomb "
                   "limit ({:.1f} % of their kt)\n",
                   100 * m["near_limit_1pct"].get<double>(),
                   100 * m["near_limit_kt_1pct"].get<double>());
      }
      if (j.contains("rate_check"))
        fmt::print("rate check: G0 at half rate {:.2f} MPa, change {:.3f} %\n",
                   j["rate_check"]["G0_half_rate_MPa"].get<double>(),
                   100 * j["rate_check"]["relative_change"].get<double>());
    } else if (*analyse) {
      const auto j = g0lab::study::analyse_directory(analyse_dir);
      fmt::print("CN-particle {:.3f} (mech {:.3f}), CN-sphere {:.3f} (mech {:.3f}), orientation "
                 "anisotropy {:.3f}, Love-Weber p {:.2f} kPa vs walls {:.2f} kPa\n",
                 j["cn_particle"].get<double>(), j["cn_particle_mech"].get<double>(),
                 j["cn_sphere"].get<double>(), j["cn_sphere_mech"].get<double>(),
                 j["orientation_anisotropy"].get<double>(), j["love_weber_p_kPa"].get<double>(),
                 j["p_mean_kPa"].get<double>());
      if (j.contains("mobilised_friction"))
        fmt::print("{:.1f} % of the clump-clump contacts within 1 % of the Coulomb limit, mean "
                   "|Ft|/(mu Fn) {:.3f}\n",
                   100 * j["mobilised_friction"]["near_limit_1pct"].get<double>(),
                   j["mobilised_friction"]["mean"].get<double>());
    } else if (*stiffness) {
      const auto summary =
          g0lab::io::read_json(std::filesystem::path(stiffness_dir) / "input.json");
      stiffness_options.skin = summary.at("preparation").at("skin_mm").get<double>() * 1e-3;
      if (!stiffness_axes.empty()) {
        stiffness_options.axes.clear();
        for (const auto& a : stiffness_axes)
          stiffness_options.axes.push_back(g0lab::axis_index(a));
      }
      const auto report = g0lab::linear::stiffness_of_directory(stiffness_dir, stiffness_options);
      std::string moduli;
      for (int axis : stiffness_options.axes) {
        const auto& j = report[g0lab::axis_name(axis)];
        moduli +=
            fmt::format("G0 {} {:.2f} MPa (nu0 {:.4f}, {} sliding; elastic {:.2f}), ",
                        g0lab::axis_name(axis), j["G0_MPa"].get<double>(), j["nu0"].get<double>(),
                        j["sliding_contacts"].get<int>(), j["G0_elastic_MPa"].get<double>());
      }
      fmt::print("stiffness of {}: {}{} dofs, {} rattlers, {} floppy modes, {:.2f} s -> {}\n",
                 report["state"].get<std::string>(), moduli, report["dofs"].get<int>(),
                 report["rattlers_removed"].get<int>(), report["floppy_modes"].get<int>(),
                 report["solve_time_s"].get<double>(),
                 (std::filesystem::path(stiffness_dir) / "stiffness.json").string());
      std::fflush(stdout); // the warnings below qualify the line
      for (const std::string& warning : g0lab::linear::stiffness_warnings(report))
        fmt::print(stderr, "g0lab: warning: {}: {}\n", stiffness_dir, warning);
    } else if (*study) {
      if (study_chain && study_collect)
        throw g0lab::InputError("--collect", "runs nothing; it cannot be given with --chain");
      const g0lab::study::StudyRunOptions options{study_series, checkpoint_interval, study_chain,
                                                  study_collect};
      return g0lab::study::run_study(study_file, study_dir, options) == 0 ? 0 : exit_run_failed;
    } else if (*submit) {
      const auto s = g0lab::study::submit_study(submit_file, submit_dir, submit_options);
      if (submit_options.dry_run) {
        fmt::print("wrote {} ({} tasks) and {}; submit with\n  sbatch {}\n  sbatch "
                   "--dependency=afterany:<array job id> {}\n",
                   s.chains_script.string(), s.tasks, s.collect_script.string(),
                   s.chains_script.string(), s.collect_script.string());
      } else {
        fmt::print("submitted job array {} ({} tasks) and job {} (collects the results once they "
                   "have run); `g0lab status {}` shows progress\n",
                   s.array_job, s.tasks, s.collect_job, submit_dir);
      }
    } else if (*status) {
      const auto st = g0lab::study::study_status(status_dir);
      if (status_as_json)
        fmt::print("{}\n", g0lab::study::status_json(st).dump(2));
      else
        fmt::print("{}", g0lab::study::status_text(st));
    } else if (*report) {
      g0lab::study::build_report(report_dir);
    } else if (*bench) {
      if (bench_threads.empty())
        bench_threads.push_back(g0lab::thread_count());
      auto packing = settled_file.empty()
                         ? g0lab::settle_pour(bench_case, settle_steps, settle_energy)
                         : g0lab::io::load_specimen(settled_file);
      if (!save_settled_file.empty())
        g0lab::io::save_specimen(packing, save_settled_file);
      for (const auto& r : g0lab::time_pour(packing, bench_case, timed_steps, bench_threads)) {
        const nlohmann::json j = {{"code", "g0lab"},
                                  {"case", r.name},
                                  {"threads", r.threads},
                                  {"clumps", r.clumps},
                                  {"spheres", r.spheres},
                                  {"steps", r.timed_steps},
                                  {"seconds", r.seconds},
                                  {"steps_per_s", std::round(r.steps_per_second * 10) / 10},
                                  {"sphere_steps_per_s", std::round(r.sphere_steps_per_second)},
                                  {"neighbours_per_sphere", r.neighbours_per_sphere},
                                  {"settle_steps", r.settle_steps},
                                  {"settled_energy_J", r.settled_energy},
                                  {"kinetic_energy_J", r.kinetic_energy}};
        fmt::print("{}\n", j.dump());
        std::fflush(stdout);
      }
    }
  } catch (const g0lab::InputError& e) {
    std::fprintf(stderr, "g0lab: input error: %s\n", e.what());
    return exit_bad_input;
  } catch (const g0lab::FileError& e) {
    std::fprintf(stderr, "g0lab: file error: %s\n", e.what());
    return exit_file_error;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "g0lab: file error: %s\n", e.what());
    return exit_file_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "g0lab: error: %s\n", e.what());
    return exit_run_failed;
  }
  return 0;
}
