// `g0lab stiffness DIR`: the linear-response solve of a prepared (or probed) specimen.
#include "command.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/linear/stiffness_solver.hpp"

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command stiffness_command(CLI::App& app, int& threads) {
  struct Options {
    std::string dir;
    std::vector<std::string> axes;
    linear::StiffnessOptions solve;
  };
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("stiffness", "Linear-response G0 and moduli in one sparse solve");
  sub->add_option("DIR", o->dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--prestress", o->solve.prestress,
                "add the geometric stiffness of the contact forces to the tangents (the followed "
                "path always has it) and report how much it changes G0");
  sub->add_option("--strain", o->solve.strain, "axial strain of the solve (default 1e-6)")
      ->check(CLI::Range(1e-12, 1e-3));
  sub->add_option("--path-steps", o->solve.path_steps,
                  "increments in which the triaxial probe is followed (default 5; 0: the tangent "
                  "at vanishing strain only)")
      ->check(CLI::Range(0, 1000));
  sub->add_option("--axes", o->axes,
                  "triaxial probe axes, the first one reported on top (default z,x,y)")
      ->delimiter(',')
      ->check(CLI::IsMember({"x", "y", "z"}));
  add_threads_option(*sub, threads);
  return {sub, [o] {
            const std::filesystem::path dir = o->dir;
            const auto input = io::read_json(dir / "input.json");
            o->solve.skin = input.at("preparation").at("skin_mm").get<double>() * 1e-3;
            if (!o->axes.empty()) {
              o->solve.axes.clear();
              for (const auto& a : o->axes)
                o->solve.axes.push_back(axis_index(a));
            }
            const auto report = linear::stiffness_of_directory(dir, o->solve);
            std::string moduli;
            for (int axis : o->solve.axes) {
              const auto& j = report[axis_name(axis)];
              moduli +=
                  fmt::format("G0 {} {:.2f} MPa (nu0 {:.4f}, {} sliding; elastic {:.2f}), ",
                              axis_name(axis), j["G0_MPa"].get<double>(), j["nu0"].get<double>(),
                              j["sliding_contacts"].get<int>(), j["G0_elastic_MPa"].get<double>());
            }
            fmt::print("stiffness of {}: {}{} dofs, {} rattlers, {} floppy modes, {:.2f} s -> {}\n",
                       report["state"].get<std::string>(), moduli, report["dofs"].get<int>(),
                       report["rattlers_removed"].get<int>(), report["floppy_modes"].get<int>(),
                       report["solve_time_s"].get<double>(), (dir / "stiffness.json").string());
            std::fflush(stdout); // the warnings below qualify the line
            for (const std::string& warning : linear::stiffness_warnings(report))
              fmt::print(stderr, "g0lab: warning: {}: {}\n", o->dir, warning);
            return 0;
          }};
}

} // namespace g0lab::cli
