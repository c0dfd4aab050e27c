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
            const auto j = study::analyse_directory(*dir);
            fmt::print("CN-particle {:.3f} (mech {:.3f}), CN-sphere {:.3f} (mech {:.3f}), "
                       "orientation anisotropy {:.3f}, Love-Weber p {:.2f} kPa vs walls {:.2f} "
                       "kPa\n",
                       j["cn_particle"].get<double>(), j["cn_particle_mech"].get<double>(),
                       j["cn_sphere"].get<double>(), j["cn_sphere_mech"].get<double>(),
                       j["orientation_anisotropy"].get<double>(),
                       j["love_weber_p_kPa"].get<double>(), j["p_mean_kPa"].get<double>());
            if (j.contains("mobilised_friction"))
              fmt::print("{:.1f} % of the clump-clump contacts within 1 % of the Coulomb limit, "
                         "mean |Ft|/(mu Fn) {:.3f}\n",
                         100 * j["mobilised_friction"]["near_limit_1pct"].get<double>(),
                         j["mobilised_friction"]["mean"].get<double>());
            return 0;
          }};
}

} // namespace g0lab::cli
