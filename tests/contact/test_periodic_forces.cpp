// Contact forces in a periodic cell: against the same clumps replicated 3 x 3 x 3 between no
// walls, the same bits on any thread count, and a contact's tangential history kept through a
// rebuild that wraps one of its clumps into the cell.
#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"

#include "../support/periodic_specimens.hpp"
#include "../support/thread_runs.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace g0lab {
namespace {

// A squeezed periodic packing in a sheared cell that deforms (h_rate: shear and compression),
// its clumps moving and spinning at random, one in ten at 1e7 rad/s (a twist of ~1 rad per step,
// beyond the batch's series: the scalar law takes those pairs).
Specimen moving_periodic_packing() {
  Specimen s = test::periodic_specimen(150, 1.5, 11, 0.85, 0.2);
  std::mt19937_64 random(5);
  std::normal_distribution<double> normal;
  const auto random_vector = [&] { return Vec3(normal(random), normal(random), normal(random)); };
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    s.clumps.velocity[c] = 1e-3 * random_vector();
    s.clumps.angular_velocity[c] = (c % 10 == 0 ? 1e7 : 10.0) * random_vector();
  }
  // m/s: the images' velocities h_rate n dwarf the clumps' own, so that a wrong one shows.
  s.cell->h_rate(0, 1) = 0.5;
  s.cell->h_rate(2, 2) = -0.3;
  NeighborList(1e-4).wrap_into_cell(s); // as a Simulation does before each build
  return s;
}

// The clumps of a periodic specimen and their 26 images as one specimen with no cell and no
// walls; copy `code` holds clumps code * N .. code * N + N - 1, moving at v + h_rate n.
Specimen replicated(const Specimen& periodic) {
  Specimen s;
  s.material = periodic.material;
  s.templates = periodic.templates;
  s.gravity = periodic.gravity;
  for (Wall& wall : s.box.walls)
    wall.active = false;
  const auto& c = periodic.clumps;
  for (int code = 0; code < PeriodicCell::images; ++code)
    for (std::size_t k = 0; k < c.size(); ++k) {
      s.add_clump(c.template_id[k], c.position[k] + periodic.cell->shift(code), c.orientation[k]);
      s.clumps.velocity.back() = c.velocity[k] + periodic.cell->shift_rate(code);
      s.clumps.angular_velocity.back() = c.angular_velocity[k];
    }
  s.update_sphere_positions();
  return s;
}

TEST(PeriodicContactForces, EqualThoseOnTheCentralCopyOfTheReplicatedClumps) {
  Specimen s = moving_periodic_packing();
  Specimen copies = replicated(s);
  const double dt = 1e-7;
  NeighborList list(1e-4), copies_list(1e-4);
  list.build(s);
  copies_list.build(copies);
  ContactForces forces, copies_forces;
  ForceStats stats;
  // The shear history builds up from the relative velocities; the steps that are not full cell
  // steps take the walled law for the batches without rows across the faces.
  for (int k = 0; k < 3; ++k) {
    s.step = k + 1;
    stats = forces.compute(s, list, dt, k == 1);
    copies_forces.compute(copies, copies_list, dt);
  }
  int across = 0;
  for (std::size_t e = 0; e < list.image.size(); ++e)
    across += list.image[e] != PeriodicCell::no_image && list.shear[e] != Vec3::Zero();
  ASSERT_GT(stats.contacts, 300);
  ASSERT_GT(across, 30); // touching across the faces
  ASSERT_GT(stats.sliding, 0);
  double force_scale = 0.0;
  for (const Vec3& f : s.clumps.force)
    force_scale = std::max(force_scale, f.norm());
  // The image of j is x_j + h n in the cell and (x + h n) + arm among the copies: its position
  // rounds differently, by eps |x| ~ 2e-18 m, against overlaps of up to ~1e-5 m, so a force of
  // F ~ delta^1.5 differs by ~1.5 F eps |x| / delta ~ 1e-12 F; 1e-10 of the largest clump force
  // leaves room for a clump's few dozen contacts and the smaller overlaps.
  const double tolerance = 1e-10 * force_scale;
  const double arm = 2e-3; // torques are forces times arms below a clump length
  const std::size_t n = s.clumps.size(), central = PeriodicCell::no_image * n;
  for (std::size_t c = 0; c < n; ++c) {
    EXPECT_NEAR((s.clumps.force[c] - copies.clumps.force[central + c]).norm(), 0.0, tolerance)
        << "clump " << c;
    EXPECT_NEAR((s.clumps.torque[c] - copies.clumps.torque[central + c]).norm(), 0.0,
                tolerance * arm)
        << "clump " << c;
  }
}

// As ContactForces.AnyThreadCountAndSplitGiveTheSameBits, with the pairs across the faces.
TEST(PeriodicContactForces, AnyThreadCountAndSplitGiveTheSameBits) {
  const Specimen s = moving_periodic_packing();
  const auto runs = test::forces_on_threads(s, {{1, {}}, {2, {}}, {2, {1.0, 4.0}}});
  EXPECT_NE(runs[2].list.thread_rows(0, 2), runs[1].list.thread_rows(0, 2));
  ASSERT_GT(runs[0].stats[2].contacts, 300);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const auto& a = runs[0].specimen.clumps;
    const auto& b = runs[r].specimen.clumps;
    for (std::size_t c = 0; c < s.clumps.size(); ++c) {
      EXPECT_EQ(a.force[c], b.force[c]) << "run " << r << ", clump " << c;
      EXPECT_EQ(a.torque[c], b.torque[c]) << "run " << r << ", clump " << c;
    }
    EXPECT_EQ(runs[0].list.shear, runs[r].list.shear) << "run " << r;
    EXPECT_EQ(runs[0].specimen.cell->stress, runs[r].specimen.cell->stress) << "run " << r;
  }
}

// The stepper sums the cell's stress by the virial's decomposition (the pairs across the faces'
// shift times force, less the clumps' positions times their forces: ContactForces::ThreadShares)
// rather than pair by pair; for any forces, balanced or not, it is the Love-Weber sum of l F over
// the contacts that the analysis takes: on the moving packing (pairs across the faces, some
// taken by the scalar law), on a full cell step the whole tensor, on another the normal ones.
TEST(PeriodicContactForces, TheCellStressIsTheLoveWeberSumOverTheContacts) {
  Specimen s = moving_periodic_packing();
  NeighborList list(1e-4);
  list.build(s);
  ContactForces forces;
  for (const bool full : {true, false}) {
    s.step = full ? 0 : 1;
    forces.compute(s, list, 1e-7, full);
    int touching_across = 0; // the pairs whose shift times force the stepper adds
    for (std::size_t e = 0; e < list.image.size(); ++e)
      touching_across += list.image[e] != PeriodicCell::no_image && list.shear[e] != Vec3::Zero();
    ASSERT_GT(touching_across, 10);
    const Mat3 love_weber = measure_state(s, list).love_weber;
    const Mat3 contacts = 0.5 * (love_weber + love_weber.transpose());
    const Mat3 stepper = s.cell->stress - s.cell->dynamic_stress;
    // Rounding: x F of positions across the cell against branches a clump long.
    const double tolerance = 1e-12 * contacts.norm();
    if (full) {
      EXPECT_GT(std::abs(contacts(0, 1)), 1e-3 * contacts.norm()); // shears to compare
      EXPECT_LT((stepper - contacts).norm(), tolerance) << stepper << "\n" << contacts;
    } else {
      EXPECT_LT((stepper - contacts).diagonal().norm(), tolerance) << stepper << "\n" << contacts;
    }
  }
}

// Two spheres touching across the x faces of a cell slide past each other along y while both
// drift along -x, until the one near the lower face crosses it and a rebuild wraps it to the
// upper side; the same motion in a cell three times as large, where nothing crosses a face, is
// the reference for the force at every step.
TEST(PeriodicContactForces, AContactAcrossAFaceKeepsItsShearWhenARebuildWrapsItsClump) {
  const double r = 1e-3, delta = 2e-6, dt = 1e-7, length = 8e-3;
  const auto pair_in_cell = [&](double cell_length, const Vec3& a, const Vec3& b) {
    Specimen s;
    s.templates.push_back(shape::collinear_template(1.0, 1, r));
    s.material.friction = 0.5;
    PeriodicCell cell;
    cell.h = cell_length * Mat3::Identity();
    s.cell = cell;
    s.add_clump(0, a, Quat::Identity());
    s.add_clump(0, b, Quat::Identity());
    for (auto& v : s.clumps.velocity)
      v = Vec3(-200.0, 0.0, 0.0); // 20 um per step: the near one crosses x = 0 in ~75 steps
    s.clumps.velocity[1].y() = 0.05;
    return s;
  };
  const Vec3 a(length - 0.5 * r, 0.5 * length, 0.5 * length);
  Specimen across = pair_in_cell(length, a, a + Vec3(2 * r - delta - length, 0, 0));
  const Vec3 centre = Vec3::Constant(1.5 * length);
  Specimen inside = pair_in_cell(3 * length, centre, centre + Vec3(2 * r - delta, 0, 0));
  NeighborList across_list(1e-4), inside_list(1e-4);
  ContactForces across_forces, inside_forces;
  std::set<int> images;
  for (int k = 0; k < 120; ++k) {
    for (auto* run : {&across, &inside}) {
      NeighborList& list = run == &across ? across_list : inside_list;
      if (list.needs_rebuild(*run)) {
        list.wrap_into_cell(*run);
        list.build(*run);
      }
      ContactForces& forces = run == &across ? across_forces : inside_forces;
      ASSERT_EQ(forces.compute(*run, list, dt).contacts, 1) << "step " << k;
      for (std::size_t c = 0; c < 2; ++c)
        run->clumps.position[c] += run->clumps.velocity[c] * dt;
      run->update_sphere_positions();
      ++run->step;
    }
    ASSERT_EQ(across_list.pair_entries(), 1u);
    images.insert(across_list.image[0]);
    const double fn = across.clumps.force[0].norm();
    EXPECT_NEAR((across.clumps.force[0] - inside.clumps.force[0]).norm(), 0.0, 1e-9 * fn)
        << "step " << k;
    EXPECT_NEAR((across_list.shear[0] - inside_list.shear[0]).norm(), 0.0, 1e-9 * fn)
        << "step " << k;
  }
  // The pair was listed with j's image across +x, then, once wrapped, with no shift.
  EXPECT_EQ(images, (std::set<int>{PeriodicCell::image_code(1, 0, 0), PeriodicCell::no_image}));
  EXPECT_GT(across_list.shear[0].norm(), 0.0);
  EXPECT_GT(across.clumps.position[1].x(), 0.5 * length); // wrapped to the upper side
}

} // namespace
} // namespace g0lab
