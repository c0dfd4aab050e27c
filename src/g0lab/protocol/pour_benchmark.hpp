// The throughput cases of shared/bench/README.md: a pour under 100 g into an open-topped box,
// settled, then a timed stretch of steps on the resting packing.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <cstdint>
#include <string>
#include <vector>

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
  double contacts_per_sphere = 0.0;   // touching subsphere pairs (last step) per subsphere
  double wall_contacts = 0.0;         // touching subsphere-wall pairs (last step)
  std::int64_t settle_steps = 0;      // steps actually taken to settle
  double settled_energy = 0.0;        // J, kinetic energy when timing started
  double kinetic_energy = 0.0;        // J, after the timed stretch
  int threads = 1;
};

// Pours case `name` ("pour-spheres" or "pour-clumps-ar1.5"; throws InputError otherwise) and
// settles it for at least min_settle_steps and then until the kinetic energy is below
// settle_energy (J): local damping dissipates collisions more slowly than the peer's e = 0.5
// dashpot, so the same resting state takes more steps (at most 2 million). The settle runs on
// all cores. The returned packing carries its contact history, ready to save or time.
Specimen settle_pour(const std::string& name, std::int64_t min_settle_steps, double settle_energy);

// Times the same settled packing once per entry of `timed_threads`, so thread scaling is
// measured on one packing; the packing moves on by timed_steps per entry. Throws InputError
// when `settled` is not a packing of case `name`.
std::vector<PourBenchmarkResult> time_pour(Specimen& settled, const std::string& name,
                                           std::int64_t timed_steps,
                                           const std::vector<int>& timed_threads);

} // namespace g0lab
