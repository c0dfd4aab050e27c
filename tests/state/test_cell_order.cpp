// Renumbering the clumps (Specimen::reorder_clumps) changes where they are stored, not the
// physics: every array and the contact history follow each clump, the forces are those of the
// same state to rounding, and the stepper keeps a packing in cell order on its schedule, the
// same bits on any thread count and through a checkpoint.
#include "../support/specimens.hpp"

#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/protocol/simulation.hpp"
#include "g0lab/state/cell_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

namespace g0lab {
namespace {

// 300 AR 1.5 clumps pressed together (most subspheres overlap one), stepped until their
// contacts carry tangential history, then stored with it.
Specimen pressed_with_history() {
  Specimen s = test::pressed_specimen(300, 1.5, 5);
  Simulation sim(s, 1e-4, 1e-7);
  sim.run(40);
  sim.store_history();
  return s;
}

std::vector<int> shuffled(std::size_t n, std::uint64_t seed) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(seed));
  return order;
}

// One force evaluation of s from its stored history on a fresh list.
ForceStats evaluate_forces(Specimen& s) {
  NeighborList list(1e-4);
  list.seed_history(s.pair_history, s.wall_history);
  list.build(s);
  return ContactForces().compute(s, list, 1e-7);
}

TEST(CellOrder, ReorderedClumpsTakeTheirSubspheresHistoryAndForcesAlong) {
  const Specimen s = pressed_with_history();
  ASSERT_GT(s.pair_history.pair.size(), 100u);
  const auto order = shuffled(s.clumps.size(), 11);
  Specimen r = s;
  const auto new_sphere = r.reorder_clumps(order);
  // Each stored pair under its new numbers, first below second, its shear (the force on the
  // first) negated where the two changed places.
  ASSERT_EQ(r.pair_history.pair.size(), s.pair_history.pair.size());
  int swapped = 0;
  for (std::size_t k = 0; k < s.pair_history.pair.size(); ++k) {
    const auto [i, j] = s.pair_history.pair[k];
    const bool swap = new_sphere[i] > new_sphere[j];
    swapped += swap;
    const std::array<int, 2> expected{std::min(new_sphere[i], new_sphere[j]),
                                      std::max(new_sphere[i], new_sphere[j])};
    EXPECT_EQ(r.pair_history.pair[k], expected);
    EXPECT_EQ(r.pair_history.shear[k], swap ? -s.pair_history.shear[k] : s.pair_history.shear[k]);
  }
  EXPECT_GT(swapped, 0);

  // The same contacts and, summed in another order, the same forces to rounding: a clump's
  // force is a sum of a few contact forces next to which the difference is a few ulps, so 1e-12
  // of the largest force bounds it with room (a lost or misassigned history shifts a tangential
  // force by up to mu Fn).
  Specimen before = s;
  const ForceStats a = evaluate_forces(before);
  const ForceStats b = evaluate_forces(r);
  EXPECT_GT(a.contacts, 150);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.sliding, b.sliding);
  double largest = 0.0;
  for (const Vec3& f : before.clumps.force)
    largest = std::max(largest, f.norm());
  for (std::size_t k = 0; k < order.size(); ++k) {
    EXPECT_LT((r.clumps.force[k] - before.clumps.force[order[k]]).norm(), 1e-12 * largest) << k;
    EXPECT_LT((r.clumps.torque[k] - before.clumps.torque[order[k]]).norm(),
              1e-12 * largest * before.templates[0].bounding_radius)
        << k;
  }
}

// Every per-clump and per-subsphere array moves with its clump, each given values of its own
// (one template's clumps share most of them, so that a forgotten array would go unseen), and
// the walls' history follows its subspheres.
TEST(CellOrder, EveryArrayAndTheWallHistoryFollowTheirClump) {
  Specimen s = test::generated_specimen(50, 1.5, 4);
  auto& c = s.clumps;
  auto& sph = s.spheres;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double x = static_cast<double>(k);
    c.velocity[k] = Vec3(x, 0.0, 0.0);
    c.angular_velocity[k] = Vec3(0.0, x, 0.0);
    c.force[k] = Vec3(0.0, 0.0, x);
    c.torque[k] = Vec3(x, x, 0.0);
    c.mass[k] = 1.0 + x;
    c.inertia[k] = Vec3(2.0 + x, 0.0, 0.0);
    c.inverse_mass[k] = 3.0 + x;
    c.inverse_inertia[k] = Vec3(4.0 + x, 0.0, 0.0);
    c.template_id[k] = static_cast<int>(k % 2);
    c.is_sphere[k] = static_cast<std::uint8_t>(k % 3 == 0);
    c.line_axis[k] = static_cast<std::int8_t>(k % 2 - 1);
  }
  for (std::size_t i = 0; i < sph.size(); ++i) {
    sph.radius[i] = 1.0 + static_cast<double>(i);
    sph.body_offset[i] = Vec3(static_cast<double>(i), 0.0, 0.0);
    sph.arm[i] = Vec3(0.0, static_cast<double>(i), 0.0);
  }
  s.wall_history.pair = {{3, 0}, {100, 5}, {200, 2}};
  s.wall_history.shear = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  Specimen r = s;
  const auto order = shuffled(c.size(), 5);
  const auto new_sphere = r.reorder_clumps(order);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int old = order[k];
    EXPECT_EQ(r.clumps.velocity[k], c.velocity[old]);
    EXPECT_EQ(r.clumps.angular_velocity[k], c.angular_velocity[old]);
    EXPECT_EQ(r.clumps.force[k], c.force[old]);
    EXPECT_EQ(r.clumps.torque[k], c.torque[old]);
    EXPECT_EQ(r.clumps.mass[k], c.mass[old]);
    EXPECT_EQ(r.clumps.inertia[k], c.inertia[old]);
    EXPECT_EQ(r.clumps.inverse_mass[k], c.inverse_mass[old]);
    EXPECT_EQ(r.clumps.inverse_inertia[k], c.inverse_inertia[old]);
    EXPECT_EQ(r.clumps.template_id[k], c.template_id[old]);
    EXPECT_EQ(r.clumps.is_sphere[k], c.is_sphere[old]);
    EXPECT_EQ(r.clumps.line_axis[k], c.line_axis[old]);
    EXPECT_EQ(r.clumps.id[k], c.id[old]);
    EXPECT_EQ(r.clumps.position[k], c.position[old]);
    EXPECT_EQ(r.clumps.orientation[k].coeffs(), c.orientation[old].coeffs());
    // Its subspheres, in their order, name it.
    ASSERT_EQ(r.clumps.first_sphere[k + 1] - r.clumps.first_sphere[k],
              c.first_sphere[old + 1] - c.first_sphere[old]);
    for (int i = c.first_sphere[old]; i < c.first_sphere[old + 1]; ++i) {
      EXPECT_EQ(new_sphere[i] - r.clumps.first_sphere[k], i - c.first_sphere[old]);
      EXPECT_EQ(r.spheres.clump[new_sphere[i]], static_cast<int>(k));
    }
  }
  for (std::size_t i = 0; i < sph.size(); ++i) {
    const int j = new_sphere[i];
    EXPECT_EQ(r.spheres.radius[j], sph.radius[i]);
    EXPECT_EQ(r.spheres.body_offset[j], sph.body_offset[i]);
    EXPECT_EQ(r.spheres.arm[j], sph.arm[i]);
    EXPECT_EQ(r.spheres.position[j], sph.position[i]);
  }
  for (std::size_t k = 0; k < s.wall_history.pair.size(); ++k) {
    const auto [i, w] = s.wall_history.pair[k];
    EXPECT_EQ(r.wall_history.pair[k], (std::array<int, 2>{new_sphere[i], w}));
    EXPECT_EQ(r.wall_history.shear[k], s.wall_history.shear[k]);
  }
}

// Where the stepper renumbers, what it renumbers into: cell order, each clump its id.
TEST(CellOrder, TheStepperStoresAShuffledPackingInCellOrder) {
  Specimen s = pressed_with_history();
  s.reorder_clumps(shuffled(s.clumps.size(), 3));
  s.step = 2000; // a renumbering step (Simulation::sort_interval_steps)
  // The bins of the lower walls' corner, each of the size of two clumps' bounding radii.
  const Vec3 origin(s.box.lower(0).position, s.box.lower(1).position, s.box.lower(2).position);
  const auto order = cell_order(s.clumps.position, origin, 2.0 * s.templates[0].bounding_radius);
  ASSERT_FALSE(std::is_sorted(order.begin(), order.end()));
  std::vector<int> expected_ids;
  for (int k : order)
    expected_ids.push_back(s.clumps.id[k]);
  Simulation sim(s, 1e-4, 1e-7);
  sim.step();
  EXPECT_EQ(s.clumps.id, expected_ids);
  // The steps between renumberings renumber nothing.
  const std::vector<int> sorted_ids = s.clumps.id;
  sim.run(998);
  EXPECT_EQ(s.clumps.id, sorted_ids);
}

// Renumbering is on the specimen's step count and from its state alone: 2500 steps over two
// renumberings give the same bits on 1 and 2 threads, and stopped at step 1500, stored and
// loaded, the run goes on to the same bits.
TEST(CellOrder, RenumberingRunsGiveTheSameBitsOnAnyThreadsAndThroughAFile) {
  const int threads_before = thread_count();
  const Specimen start = pressed_with_history();
  std::vector<Specimen> ends;
  for (int threads : {1, 2}) {
    set_openmp_thread_count(threads);
    Specimen s = start;
    s.step = 0;
    Simulation sim(s, 1e-4, 1e-7);
    sim.run(2500);
    ends.push_back(s);
  }
  set_openmp_thread_count(threads_before);
  Specimen s = start;
  s.step = 0;
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "g0lab_cell_order";
  {
    Simulation sim(s, 1e-4, 1e-7);
    sim.run(1500);
    sim.store_history();
    io::save_specimen(s, file);
  }
  Specimen resumed = io::load_specimen(file);
  std::filesystem::remove(file);
  {
    Simulation sim(resumed, 1e-4, 1e-7);
    sim.run(1000);
  }
  ends.push_back(resumed);
  EXPECT_NE(ends[0].clumps.id, start.clumps.id); // the packing moved out of its order
  for (const Specimen& e : {ends[1], ends[2]}) {
    EXPECT_EQ(e.clumps.id, ends[0].clumps.id);
    EXPECT_EQ(e.clumps.position, ends[0].clumps.position);
    EXPECT_EQ(e.clumps.velocity, ends[0].clumps.velocity);
  }
}

} // namespace
} // namespace g0lab
