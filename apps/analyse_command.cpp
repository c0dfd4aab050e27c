// `g0lab analyse DIR`: the microstructure of a prepared specimen.
#include "command.hpp"

#include "g0lab/study/measure_jobs.hpp"

#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command analyse_command(CLI::App& app, int& threads) {
  auto dir = std::make_shared<std::string>();
  auto* sub =
      app.add_subcommand("analyse", "Microstructure of a prepared specimen (analysis.json)");
  sub->add_option("DIR", *dir, "folder written by prepare")
      ->required()
      ->check(CLI::ExistingDirectory);
  add_threads_option(*sub, threads);
  return {sub, [dir] {
            const Microstructure m = study::analyse_directory(*dir).prepared;
            const StateMeasures& s = m.state;
            // A periodic cell has no walls: its stress is the Love-Weber stress itself.
            const std::string versus =
                s.periodic ? std::string(" (periodic cell)")
                           : fmt::format(" vs walls {:.2f} kPa", s.mean_stress / 1e3);
            fmt::print("CN-particle {:.3f} (mech {:.3f}), CN-sphere {:.3f} (mech {:.3f}), "
                       "orientation anisotropy {:.3f}, Love-Weber p {:.2f} kPa{}\n",
                       s.cn_particle.raw, s.cn_particle.mechanical, s.cn_sphere.raw,
                       s.cn_sphere.mechanical, deviatoric_intensity(s.orientation_fabric),
                       s.love_weber.trace() / 3e3, versus);
            if (m.friction)
              fmt::print("{:.1f} % of the clump-clump contacts within 1 % of the Coulomb limit, "
                         "mean |Ft|/(mu Fn) {:.3f}\n",
                         100 * m.friction->fraction_near_limit[1], m.friction->mean);
            return 0;
          }};
}

} // namespace g0lab::cli
