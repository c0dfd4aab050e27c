// `g0lab prepare SPECIMEN -o DIR`: one specimen generated and compressed (protocol steps 1-4).
#include "command.hpp"
#include "terminal_reporter.hpp"

#include "g0lab/io/toml_reader.hpp"
#include "g0lab/study/specimen_job.hpp"

#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command prepare_command(CLI::App& app, int& threads) {
  struct Options {
    double progress_interval = default_progress_interval_s;
    std::string file, dir;
    double checkpoint_interval = study::default_checkpoint_interval_s;
  };
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("prepare", "Generate and isotropically compress one specimen");
  sub->add_option("SPECIMEN", o->file, "specimen TOML file")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", o->dir, "result folder (rerun to resume)")->required();
  add_checkpoint_option(*sub, o->checkpoint_interval);
  add_progress_option(*sub, o->progress_interval);
  add_threads_option(*sub, threads);
  return {sub, [o] {
            const auto input = io::read_specimen_file(o->file);
            TerminalReporter reporter(true, o->progress_interval);
            const PreparationReport r = study::prepare_to_directory(
                input, o->dir, "prepare", reporter, {}, o->checkpoint_interval);
            fmt::print("prepared {} clumps: e0 {:.4f}, p {:.1f} kPa, CN-particle {:.3f}, "
                       "CN-sphere {:.3f}, {} steps in {:.1f} s -> {}\n",
                       r.clumps, r.state.void_ratio, r.state.mean_stress / 1e3,
                       r.state.cn_particle.raw, r.state.cn_sphere.raw, r.result.steps,
                       r.wall_time_s, o->dir);
            if (r.resumes > 0)
              fmt::print("(resumed from its checkpoint; the wall time includes the runs before)\n");
            return 0;
          }};
}

} // namespace g0lab::cli
