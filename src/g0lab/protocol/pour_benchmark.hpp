// The throughput cases of shared/bench/README.md: a pour under 100 g into an open-topped box,
// settled, then a timed stretch of steps on the resting packing.
#pragma once

#include <cstdint>
#include <string>

namespace g0lab {

struct PourBenchmarkResult {
  std::string name;
  int clumps = 0;
  int spheres = 0;
  std::int64_t timed_steps = 0;
  double seconds = 0.0;
  double steps_per_second = 0.0;
  double sphere_steps_per_second = 0.0;
  double neighbours_per_sphere = 0.0; // half-list entries per subsphere
  double kinetic_energy = 0.0;        // J, after the timed stretch (shows it settled)
  int threads = 1;
};

// `name` is "pour-spheres" or "pour-clumps-ar1.5"; throws InputError otherwise.
PourBenchmarkResult run_pour_benchmark(const std::string& name, std::int64_t settle_steps,
                                       std::int64_t timed_steps);

} // namespace g0lab
