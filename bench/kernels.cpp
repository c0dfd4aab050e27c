// Kernel benchmarks: neighbour-list build, one force evaluation and one clump advance on a
// compressed packing of 4000 spheres (argument 1) or AR 1.5 clumps (argument 2: 24000
// subspheres), the costs of a step; a whole step and the blow-up check that steps run every
// Simulation::check_interval_steps, for its share of the cost; forces and a step of the same
// packing periodic against walled. Run: build/g0lab_kernels
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/integrate/leapfrog.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <random>

#include <unistd.h>

namespace {

// How far packed_clumps pulls the clumps towards the centre: spheres, or AR 1.5 clumps.
double pull(const benchmark::State& state) {
  return state.range(0) == 1 ? 0.74 : 0.88;
}

// 4000 spheres or AR 1.5 clumps (or `particles` of them) placed at the generation's solid
// fraction, then pulled towards the centre
// until a subsphere has about as many touching partners as in the settled pour (~2.7 per
// sphere in the half list for spheres). Small random velocities and spins make the signs that
// damping and sliding branch on as unpredictable as in a resting packing.
g0lab::Specimen packed_clumps(const benchmark::State& state, int particles = 4000) {
  g0lab::Specimen s;
  const bool spheres = state.range(0) == 1;
  s.templates.push_back(g0lab::shape::protocol_template(spheres ? 1.0 : 1.5));
  g0lab::GenerationSettings g;
  g.particles = particles;
  g0lab::generate_specimen(s, g);
  const g0lab::Vec3 centre = 0.5 * g0lab::Vec3::Constant(s.box.length(0));
  for (auto& x : s.clumps.position)
    x = centre + pull(state) * (x - centre);
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    s.clumps.velocity[c] = 1e-3 * g0lab::Vec3(normal(random), normal(random), normal(random));
    s.clumps.angular_velocity[c] = g0lab::Vec3(normal(random), normal(random), normal(random));
  }
  s.update_sphere_positions();
  return s;
}

// The packing of packed_clumps in the cube it was pulled into: between six walls moved in to
// that cube (argument periodic 0), or periodic in it (1: the walls take no part). The same
// clumps at the same density, so that the two differ by what a periodic cell costs: the pairs
// across its faces with their images in place of the contacts with the walls.
// The cases of walled_or_periodic: spheres and clumps, each between walls and in a cell.
void walled_and_periodic(benchmark::internal::Benchmark* b) {
  b->ArgNames({"shape", "periodic"});
  for (int shape : {1, 2})
    for (int periodic : {0, 1})
      b->Args({shape, periodic});
}

g0lab::Specimen walled_or_periodic(const benchmark::State& state) {
  g0lab::Specimen s = packed_clumps(state);
  const double side = pull(state) * s.box.length(0);
  const g0lab::Vec3 lower = g0lab::Vec3::Constant(0.5 * (s.box.length(0) - side));
  if (state.range(1) == 1) {
    g0lab::PeriodicCell cell;
    cell.h = side * g0lab::Mat3::Identity();
    cell.origin = lower;
    s.cell = cell;
  } else {
    s.box = g0lab::WallBox::cube(lower, lower + g0lab::Vec3::Constant(side));
  }
  return s;
}

void BM_NeighborBuild(benchmark::State& state) {
  const auto s = packed_clumps(state);
  g0lab::NeighborList list(0.1e-3);
  for (auto _ : state) {
    list.build(s);
    benchmark::DoNotOptimize(list.partner.data());
  }
  state.counters["entries_per_sphere"] = double(list.pair_entries()) / s.spheres.size();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_NeighborBuild)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The rebuild test of every step (NeighborList::needs_rebuild) after the particles moved a
// little, each rotated and shifted (less than the skin: the test must look at all of them).
void BM_NeedsRebuild(benchmark::State& state) {
  auto s = packed_clumps(state);
  g0lab::NeighborList list(0.1e-3);
  list.build(s);
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    s.clumps.position[c] += g0lab::Vec3(1e-6, -2e-6, 1e-6) * double(c % 7);
    s.clumps.orientation[c] =
        (s.clumps.orientation[c] * g0lab::Quat(Eigen::AngleAxisd(1e-4, g0lab::Vec3::UnitY())))
            .normalized();
  }
  s.update_sphere_positions();
  bool rebuild = false;
  for (auto _ : state) {
    rebuild = list.needs_rebuild(s);
    benchmark::DoNotOptimize(rebuild);
  }
  if (rebuild)
    state.SkipWithError("the moves were meant to stay within the skin");
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_NeedsRebuild)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// A build of the same particles between walls or in a periodic cell (as BM_StepPeriodic).
void BM_NeighborBuildPeriodic(benchmark::State& state) {
  auto s = walled_or_periodic(state);
  g0lab::NeighborList list(0.1e-3);
  list.wrap_into_cell(s);
  for (auto _ : state) {
    list.build(s);
    benchmark::DoNotOptimize(list.partner.data());
  }
  state.counters["entries_per_sphere"] = double(list.pair_entries()) / s.spheres.size();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_NeighborBuildPeriodic)->Apply(walled_and_periodic)->Unit(benchmark::kMillisecond);

void BM_ContactForces(benchmark::State& state) {
  auto s = packed_clumps(state);
  g0lab::NeighborList list(0.1e-3);
  list.build(s);
  g0lab::ContactForces forces;
  g0lab::ForceStats stats = forces.compute(s, list, 1e-7); // carried shear from here on
  for (auto _ : state)
    stats = forces.compute(s, list, 1e-7);
  state.counters["contacts_per_sphere"] = double(stats.contacts) / s.spheres.size();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// One force evaluation of the same particles periodic or walled (the target: a periodic step
// costs at most 10 % more).
void BM_ContactForcesPeriodic(benchmark::State& state) {
  auto s = walled_or_periodic(state);
  g0lab::NeighborList list(0.1e-3);
  list.wrap_into_cell(s);
  list.build(s);
  g0lab::ContactForces forces;
  g0lab::ForceStats stats = forces.compute(s, list, 1e-7); // carried shear from here on
  for (auto _ : state)
    stats = forces.compute(s, list, 1e-7);
  state.counters["contacts_per_sphere"] = double(stats.contacts) / s.spheres.size();
  // The list's length beside the time: the pairs across the faces are entries that the walled
  // list does not have, so that a longer time per entry is the cost of the images themselves.
  state.counters["entries_per_sphere"] = double(list.pair_entries()) / s.spheres.size();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_ContactForcesPeriodic)->Apply(walled_and_periodic)->Unit(benchmark::kMillisecond);

void BM_AdvanceClumps(benchmark::State& state) {
  auto s = packed_clumps(state);
  for (auto _ : state)
    g0lab::advance_clumps(s, 1e-9);
  state.SetItemsProcessed(state.iterations() * s.clumps.size());
}
BENCHMARK(BM_AdvanceClumps)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// A whole step (neighbour check, forces, walls, advance) with a step short enough that the
// compressed packing stays put over the iterations; includes the check every 32 steps.
void BM_Step(benchmark::State& state) {
  auto s = packed_clumps(state);
  g0lab::Simulation sim(s, 0.1e-3, 1e-9);
  for (auto _ : state)
    sim.step();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_Step)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// A whole step of the same particles periodic or walled (as BM_Step).
void BM_StepPeriodic(benchmark::State& state) {
  auto s = walled_or_periodic(state);
  g0lab::Simulation sim(s, 0.1e-3, 1e-9);
  const int builds_before = sim.neighbors().builds();
  for (auto _ : state)
    sim.step();
  state.counters["entries_per_sphere"] = double(sim.neighbors().pair_entries()) / s.spheres.size();
  state.counters["builds_per_1000_steps"] =
      1000.0 * (sim.neighbors().builds() - builds_before) / state.iterations();
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_StepPeriodic)->Apply(walled_and_periodic)->Unit(benchmark::kMillisecond);

// The blow-up check alone: its cost per step is this / Simulation::check_interval_steps.
void BM_CheckState(benchmark::State& state) {
  auto s = packed_clumps(state);
  g0lab::Simulation sim(s, 0.1e-3, 1e-9);
  sim.step();
  for (auto _ : state)
    sim.check_state();
  state.SetItemsProcessed(state.iterations() * s.clumps.size());
}
BENCHMARK(BM_CheckState)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// Resident memory of the process, bytes (Linux), for the memory a step's data takes.
double resident_bytes() {
  std::ifstream status("/proc/self/statm");
  long pages = 0, resident = 0;
  status >> pages >> resident;
  return static_cast<double>(resident) * sysconf(_SC_PAGESIZE);
}

// A step against the number of particles (argument 2): its cost per subsphere should not grow
// with N while the data is sorted in space (generation stores clumps in cell order). Memory:
// what the packing, its neighbour list and the stepper's buffers add to the process.
void BM_StepSize(benchmark::State& state) {
  const double before = resident_bytes();
  auto s = packed_clumps(state, static_cast<int>(state.range(1)));
  g0lab::Simulation sim(s, 0.1e-3, 1e-9);
  sim.step();
  const double memory = resident_bytes() - before;
  for (auto _ : state)
    sim.step();
  state.counters["bytes_per_particle"] = memory / s.clumps.size();
  state.counters["entries_per_sphere"] = double(sim.neighbors().pair_entries()) / s.spheres.size();
  state.counters["ns_per_sphere_step"] =
      benchmark::Counter(double(state.iterations()) * s.spheres.size() * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(state.iterations() * s.spheres.size());
}
BENCHMARK(BM_StepSize)
    ->Args({1, 4000})
    ->Args({1, 16000})
    ->Args({1, 64000})
    ->Args({1, 256000})
    ->Args({2, 4000})
    ->Args({2, 16000})
    ->Args({2, 64000})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
