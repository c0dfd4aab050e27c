#include "g0lab/protocol/pour_benchmark.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <chrono>
#include <fmt/format.h>

namespace g0lab {

namespace {

double kinetic_energy(const Specimen& s) {
  double e = 0.0;
  for (std::size_t c = 0; c < s.clumps.size(); ++c)
    e += 0.5 * s.clumps.mass[c] * s.clumps.velocity[c].squaredNorm();
  return e;
}

const shape::ClumpTemplate& case_template(const std::string& name) {
  static const auto spheres = shape::collinear_template(1.0, 1, 1e-3);
  static const auto clumps = shape::protocol_template(1.5, 1e-3);
  if (name == "pour-spheres")
    return spheres;
  if (name == "pour-clumps-ar1.5")
    return clumps;
  throw InputError("CASE", "unknown benchmark; the cases are pour-spheres and pour-clumps-ar1.5");
}

} // namespace

// The peer runs the case with a 0.2 mm skin and a 2e-7 s step.
constexpr double bench_skin = 0.2e-3, bench_time_step = 2e-7;

Specimen settle_pour(const std::string& name, std::int64_t min_settle_steps, double settle_energy) {
  Specimen s;
  s.templates.push_back(case_template(name));
  // Young's modulus 66.7 GPa with nu = 0.15 is G = 29 GPa; friction 0.5 everywhere.
  s.material.friction = 0.5;
  s.material.wall_friction = 0.5;
  s.gravity = Vec3(0.0, 0.0, -981.0);
  s.box = WallBox::cube(Vec3::Zero(), Vec3(0.0305, 0.0305, 0.125));
  s.box.upper(2).active = false;
  GenerationSettings g;
  g.particles = 4000;
  g.seed = 49979687;
  place_clumps(s, g, Vec3(0.001, 0.001, 0.001), Vec3(0.0295, 0.0295, 0.124));

#ifdef _OPENMP
  omp_set_num_threads(omp_get_num_procs());
#endif
  Simulation sim(s, bench_skin, bench_time_step); // walls fixed: the default drive
  sim.run(min_settle_steps);
  while (kinetic_energy(s) > settle_energy && s.step < 2'000'000)
    sim.run(10000);
  sim.store_history();
  return s;
}

std::vector<PourBenchmarkResult> time_pour(Specimen& s, const std::string& name,
                                           std::int64_t timed_steps,
                                           const std::vector<int>& timed_threads) {
  const auto& t = case_template(name);
  if (s.clumps.size() != 4000 || s.templates.size() != 1 ||
      s.templates[0].sphere_radii != t.sphere_radii)
    throw InputError("--settled", fmt::format("the packing is not one of case {}; settle it with "
                                              "--save-settled and the same CASE",
                                              name));
  const std::int64_t settle_steps = s.step;
  const double settled_energy = kinetic_energy(s);
  Simulation sim(s, bench_skin, bench_time_step);
  std::vector<PourBenchmarkResult> results;
  for (int threads : timed_threads) {
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    enable_flush_to_zero(); // a new thread team
    const auto start = std::chrono::steady_clock::now();
    sim.run(timed_steps);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    PourBenchmarkResult r;
    r.settle_steps = settle_steps;
    r.settled_energy = settled_energy;
    r.name = name;
    r.clumps = static_cast<int>(s.clumps.size());
    r.spheres = static_cast<int>(s.spheres.size());
    r.timed_steps = timed_steps;
    r.seconds = seconds;
    r.steps_per_second = timed_steps / seconds;
    r.sphere_steps_per_second = r.steps_per_second * r.spheres;
    r.neighbours_per_sphere = static_cast<double>(sim.neighbors().pair_entries()) / r.spheres;
    r.contacts_per_sphere = static_cast<double>(sim.stats().contacts) / r.spheres;
    r.wall_contacts = sim.stats().wall_contacts;
    r.kinetic_energy = kinetic_energy(s);
    r.threads = thread_count();
    results.push_back(r);
  }
  return results;
}

} // namespace g0lab
