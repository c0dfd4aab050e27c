// `g0lab report DIR`: fits, summary, claims, figures and report again from results.json.
#include "command.hpp"

#include "g0lab/study/study_runner.hpp"

#include <memory>

namespace g0lab::cli {

Command report_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("report", "Rebuild fits, figures and report from results.json");
  sub->add_option("DIR", *dir, "study result folder")->required()->check(CLI::ExistingDirectory);
  return {sub, [dir] {
            study::build_report(*dir);
            return 0;
          }};
}

} // namespace g0lab::cli
