// `g0lab stiffness DIR`: the linear-response solve of a prepared (or probed) specimen.
#include "command.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/io/prepare_input.hpp"
#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/study/measure_jobs.hpp"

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
            o->solve.skin = io::read_stepping(dir / "input.json").skin;
            if (!o->axes.empty()) {
              o->solve.axes.clear();
              for (const auto& a : o->axes)
                o->solve.axes.push_back(axis_index(a));
            }
            const linear::StiffnessReport report = study::stiffness_of_directory(dir, o->solve);
            std::string moduli;
            for (const linear::AxisStiffness& a : report.axes)
              moduli += fmt::format("G0 {} {:.2f} MPa (nu0 {:.4f}, {} sliding; elastic {:.2f}), ",
                                    axis_name(a.axis), a.answer().g0 / 1e6, a.answer().nu0,
                                    a.sliding_contacts, a.elastic.g0 / 1e6);
            fmt::print("stiffness of {}: {}{} dofs, {} rattlers, {} floppy modes, {:.2f} s -> {}\n",
                       study::stiffness_state(dir), moduli, report.dofs, report.rattlers_removed,
                       report.floppy_modes, report.solve_time_s, (dir / "stiffness.json").string());
            if (const auto& t = report.tensor) { // a periodic specimen: its cell's six strains
              const auto e = linear::engineering_constants(t->relaxed);
              const auto slide = linear::engineering_constants(t->coulomb);
              const auto affine = linear::engineering_constants(t->affine);
              fmt::print(
                  "stiffness tensor: relaxed G_yz {:.2f}, G_xz {:.2f}, G_xy {:.2f} MPa, "
                  "Zener ratio {:.3f}; with the Coulomb limit G_xy {:.2f} MPa; affine G_xy {:.2f} "
                  "MPa -> {}\n",
                  e.shear[0] / 1e6, e.shear[1] / 1e6, e.shear[2] / 1e6, e.zener,
                  slide.shear[2] / 1e6, affine.shear[2] / 1e6, (dir / "tensor.json").string());
            }
            std::fflush(stdout); // the warnings below qualify the line
            for (const std::string& warning : linear::stiffness_warnings(report))
              fmt::print(stderr, "g0lab: warning: {}: {}\n", o->dir, warning);
            return 0;
          }};
}

} // namespace g0lab::cli
