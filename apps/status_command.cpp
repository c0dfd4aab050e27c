// `g0lab status DIR`: how far a study is (study/study_status.hpp).
#include "command.hpp"

#include "g0lab/study/study_status.hpp"

#include <fmt/format.h>
#include <memory>

namespace g0lab::cli {

Command status_command(CLI::App& app) {
  struct Options {
    std::string dir;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("status",
                                 "How far a study is: finished, checkpointed, failed, not started");
  sub->add_option("DIR", o->dir, "study result folder")->required()->check(CLI::ExistingDirectory);
  sub->add_flag("--json", o->json, "print it as JSON");
  return {sub, [o] {
            const auto st = study::study_status(o->dir);
            if (o->json)
              fmt::print("{}\n", study::status_json(st).dump(2));
            else
              fmt::print("{}", study::status_text(st));
            return 0;
          }};
}

} // namespace g0lab::cli
