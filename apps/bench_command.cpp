// `g0lab bench CASE`: a throughput case of shared/bench, one JSON line per thread count.
#include "command.hpp"

#include "g0lab/core/parallel.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/protocol/pour_benchmark.hpp"

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace g0lab::cli {

namespace {

// The ratio against the peer code depends on the CPU (docs/performance.md): each line names it
// and the vector instructions this binary was built for.
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos)
      return line.substr(line.find(':') + 2);
  return "unknown";
}

constexpr const char* built_simd() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__)
  return "avx2";
#elif defined(__AVX__)
  return "avx";
#else
  return "sse2 or none";
#endif
}

} // namespace

Command bench_command(CLI::App& app, int& threads) {
  struct Options {
    std::string name, settled_file, save_settled_file;
    std::int64_t settle_steps = 90000, timed_steps = 10000;
    double settle_energy = 2e-4;
    std::vector<int> threads;
  };
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("bench", "Run a throughput case of shared/bench (one JSON line)");
  sub->add_option("CASE", o->name, "pour-spheres | pour-clumps-ar1.5")->required();
  sub->add_option("--settle-steps", o->settle_steps, "least steps before timing (default 90000)");
  sub->add_option("--settle-energy", o->settle_energy,
                  "then settle until the kinetic energy is below this, J (default 2e-4, the "
                  "peer's after its settle)");
  sub->add_option("--timed-steps", o->timed_steps, "timed steps (default 10000)");
  sub->add_option("--timed-threads", o->threads,
                  "time the same settled packing with each of these thread counts (e.g. 1,2)")
      ->delimiter(',');
  sub->add_option("--settled", o->settled_file,
                  "time this packing (saved by --save-settled) instead of pouring one: builds "
                  "compared side by side skip the settle")
      ->check(CLI::ExistingFile);
  sub->add_option("--save-settled", o->save_settled_file,
                  "after settling, save the packing to this file");
  add_threads_option(*sub, threads);
  return {sub, [o] {
            if (o->threads.empty())
              o->threads.push_back(thread_count());
            auto packing = o->settled_file.empty()
                               ? settle_pour(o->name, o->settle_steps, o->settle_energy)
                               : io::load_specimen(o->settled_file);
            if (!o->save_settled_file.empty())
              io::save_specimen(packing, o->save_settled_file);
            const std::string cpu = cpu_model();
            for (const auto& r : time_pour(packing, o->name, o->timed_steps, o->threads)) {
              const nlohmann::json j = {
                  {"code", "g0lab"},
                  {"case", r.name},
                  {"threads", r.threads},
                  {"clumps", r.clumps},
                  {"spheres", r.spheres},
                  {"steps", r.timed_steps},
                  {"seconds", r.seconds},
                  {"steps_per_s", std::round(r.steps_per_second * 10) / 10},
                  {"sphere_steps_per_s", std::round(r.sphere_steps_per_second)},
                  {"neighbours_per_sphere", r.neighbours_per_sphere},
                  {"contacts_per_sphere", r.contacts_per_sphere},
                  {"wall_contacts", r.wall_contacts},
                  {"settle_steps", r.settle_steps},
                  {"settled_energy_J", r.settled_energy},
                  {"kinetic_energy_J", r.kinetic_energy},
                  {"cpu", cpu},
                  {"simd", built_simd()}};
              fmt::print("{}\n", j.dump());
              std::fflush(stdout);
            }
            return 0;
          }};
}

} // namespace g0lab::cli
