// `g0lab probe DIR`: the drained triaxial small-strain probe of a prepared specimen.
#include "command.hpp"
#include "terminal_reporter.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/study/measure_jobs.hpp"

#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command probe_command(CLI::App& app, int& threads) {
  struct Options {
    double progress_interval = default_progress_interval_s;
    std::string dir, axis = "z", creep = "probe", shear;
    study::ProbeOptions probe;
  };
  auto o = std::make_shared<Options>();
  auto* sub =
      app.add_subcommand("probe", "Drained triaxial small-strain probe of a prepared specimen");
  sub->add_option("DIR", o->dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);
  auto* axis =
      sub->add_option("--axis", o->axis, "probe axis")->check(CLI::IsMember({"x", "y", "z"}));
  sub->add_option("--shear", o->shear,
                  "a periodic specimen: simple shear instead, x_a moving with x_b for 'ab' (G0 is "
                  "then G_ab, at --strain-rate as the shear strain rate)")
      ->check(CLI::IsMember({"xy", "yx", "yz", "zy", "zx", "xz"}))
      ->excludes(axis);
  sub->add_option("--strain-rate", o->probe.strain_rate, "axial strain rate, 1/s (default 5e-4)")
      ->check(CLI::Range(1e-9, 1.0));
  sub->add_option("--gamma", o->probe.gamma_levels, "shear strain level(s) to reach (default 1e-6)")
      ->delimiter(',')
      ->check(CLI::Range(1e-9, 1e-2));
  sub->add_flag("--check-rate", o->probe.check_rate, "repeat at half the rate and compare G0");
  sub->add_option("--max-holds", o->probe.max_holds,
                  "creep holds of 10000 steps allowed before giving up (default 10)")
      ->check(CLI::Range(1, 10000));
  sub->add_option("--creep", o->creep,
                  "a specimen still creeping after the holds: 'probe' (probe it; the creep's share "
                  "of G0 is its uncertainty) or 'refuse' (fail); default probe")
      ->check(CLI::IsMember({"probe", "refuse"}));
  sub->add_option("--unload-reload", o->probe.conditioning.unload_fraction,
                  "before the holds, unload isotropically to (1 - F) p0 and reload (default 0: "
                  "none)")
      ->check(CLI::Range(0.0, 0.49));
  sub->add_option("--rest-friction", o->probe.conditioning.rest_friction,
                  "before the holds, rest at p0 with this friction, then the probe's (default 0: "
                  "none)")
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--conditioning-steps", o->probe.conditioning.steps,
                  "steps of each conditioning phase (default 20000)")
      ->check(CLI::Range(1, 100000000));
  add_progress_option(*sub, o->progress_interval);
  add_threads_option(*sub, threads);
  return {sub, [o] {
            o->probe.axis = axis_index(o->axis);
            if (!o->shear.empty())
              o->probe.shear =
                  std::array{axis_index(o->shear.substr(0, 1)), axis_index(o->shear.substr(1, 1))};
            o->probe.probe_creeping = o->creep == "probe";
            TerminalReporter reporter(true, o->progress_interval);
            const ProbeReport p = study::probe_directory(o->dir, o->probe, reporter);
            const ProbeResult& r = p.result;
            // Simple shear measures G_ab and no Poisson ratio.
            const bool shear = o->probe.shear.has_value();
            fmt::print("probe {}: {} {:.2f} MPa (secant {:.2f}){}, gamma {:.3g}, sliding {:.4f}, "
                       "drift {:.3g} 1/s, {} steps in {:.1f} s\n",
                       shear ? "shear " + o->shear : o->axis, shear ? "G_" + o->shear : "G0",
                       p.answer().g0 / 1e6, p.answer().g0_secant / 1e6,
                       shear ? "" : fmt::format(", nu0 {:.4f}", p.answer().nu0),
                       r.curve.back().gamma - r.curve.front().gamma, r.max_sliding_fraction,
                       r.drift_rate, r.steps, r.wall_time);
            if (r.crept)
              fmt::print(
                  "the specimen still crept after {} holds: the creep's gamma rate is {:.1f} % "
                  "of the probe's, so G0 is uncertain by about that much; the linear solve "
                  "(g0lab stiffness) measures the held state without creep\n",
                  r.holds, 100 * r.creep_uncertainty);
            if (p.start && p.start->friction)
              fmt::print("at the probe's start {:.1f} % of the contacts were within 1 % of the "
                         "Coulomb limit ({:.1f} % of their kt)\n",
                         100 * p.start->friction->fraction_near_limit[1],
                         100 * p.start->friction->stiffness_fraction_near_limit[1]);
            if (p.rate_check)
              fmt::print("rate check: G0 at half rate {:.2f} MPa, change {:.3f} %\n",
                         p.rate_check->half_rate.g0 / 1e6, 100 * p.rate_check->relative_change);
            return 0;
          }};
}

} // namespace g0lab::cli
