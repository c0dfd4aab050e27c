// The force kernel runs the pair law in SIMD batches (pair_batch.hpp). Here it is held to the
// scalar functions of contact_geometry.hpp and hertz_mindlin.hpp, evaluated pair by pair in the
// test, on a packing of AR 1.5 clumps (and one of spheres, whose law assumes zero arms and one
// radius) whose history mixes every case the lanes must select between: no shear, elastic and
// capped shear, shear with a component along the new normal, and spins whose twist lies beyond
// the batch's series (the kernel hands those to the scalar law).
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"

#include "../support/specimens.hpp"

#include <gtest/gtest.h>
#include <random>

namespace g0lab {
namespace {

void expect_batched_law_matches_the_scalar_law(double aspect_ratio, bool sphere_packing) {
  Specimen s = test::pressed_specimen(300, aspect_ratio, 5);
  const double dt = 1e-7;
  std::mt19937_64 random(3);
  std::normal_distribution<double> normal;
  const auto random_vector = [&] { return Vec3(normal(random), normal(random), normal(random)); };
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    s.clumps.velocity[c] = 1e-3 * random_vector();
    // One clump in ten spins at 1e7 rad/s: a twist of ~1 rad per step, where the series of
    // the batch would be wrong by ~3e-7 and the kernel must use the scalar law.
    s.clumps.angular_velocity[c] = (c % 10 == 0 ? 1e7 : 10.0) * random_vector();
  }
  NeighborList list(1e-4);
  list.build(s);
  ASSERT_EQ(list.sphere_packing(), sphere_packing);
  // History: a quarter of the entries none, the rest random forces up to 2 mu Fn (half of
  // them capped at once), not in the tangent plane.
  const double e_star = s.material.effective_young(), g_star = s.material.effective_shear();
  const auto& sph = s.spheres;
  int large_twists = 0, capped = 0, touching = 0;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const auto g = contact::sphere_pair_geometry(sph, i, list.partner[e]);
      const double fn =
          g.touching() ? contact::hertz_normal(e_star, g.radius, g.overlap).force : 1.0;
      const Vec3 history = (2.0 * 0.5 * fn / 3.0) * random_vector();
      list.shear[e] = e % 4 == 0 ? Vec3::Zero() : history;
    }
  const std::vector<Vec3> old_shear = list.shear;

  // The reference: the scalar law, pair by pair, on a copy of the state.
  std::vector<Vec3> force(s.clumps.size()), torque(s.clumps.size(), Vec3::Zero());
  for (std::size_t c = 0; c < s.clumps.size(); ++c)
    force[c] = s.clumps.mass[c] * s.gravity;
  std::vector<Vec3> new_shear = old_shear;
  double force_scale = 0.0;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const int j = list.partner[e];
      const auto g = contact::sphere_pair_geometry(sph, i, j);
      if (!g.touching()) {
        new_shear[e] = Vec3::Zero();
        continue;
      }
      ++touching;
      const int a = sph.clump[i], b = sph.clump[j];
      const auto fn = contact::hertz_normal(e_star, g.radius, g.overlap);
      const double kt = contact::mindlin_stiffness(g_star, fn.contact_radius);
      const Vec3 wa = s.clumps.angular_velocity[a], wb = s.clumps.angular_velocity[b];
      const Vec3 du =
          (s.clumps.velocity[a] + wa.cross(g.arm1) - s.clumps.velocity[b] - wb.cross(g.arm2)) * dt;
      const double twist = 0.5 * (wa + wb).dot(g.normal) * dt;
      large_twists += twist * twist >= 0.0025;
      const auto shear =
          contact::mindlin_update(contact::carry_shear(old_shear[e], g.normal, twist),
                                  du - du.dot(g.normal) * g.normal, kt, 0.5, fn.force);
      capped += shear.sliding;
      new_shear[e] = shear.force;
      const Vec3 f = shear.force - fn.force * g.normal;
      force[a] += f;
      torque[a] += g.arm1.cross(f);
      force[b] -= f;
      torque[b] -= g.arm2.cross(f);
      force_scale = std::max(force_scale, f.norm());
    }
  ASSERT_GT(touching, sphere_packing ? 300 : 600);
  ASSERT_GT(large_twists, 20);
  ASSERT_GT(capped, touching / 4);
  ASSERT_LT(capped, touching);

  ContactForces kernel;
  const auto stats = kernel.compute(s, list, dt);
  EXPECT_EQ(stats.contacts, touching);
  EXPECT_EQ(stats.sliding, capped);
  // Same formulas, other order of operations (and fused multiply-adds): agreement to rounding
  // of the largest force, ~1e-16 relative, summed over a clump's few dozen contacts.
  const double tolerance = 1e-13 * force_scale;
  for (std::size_t e = 0; e < list.shear.size(); ++e)
    EXPECT_NEAR((list.shear[e] - new_shear[e]).norm(), 0.0, tolerance) << "entry " << e;
  const double arm = 2e-3; // torques are forces times arms below a clump length
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    EXPECT_NEAR((s.clumps.force[c] - force[c]).norm(), 0.0, tolerance) << "clump " << c;
    EXPECT_NEAR((s.clumps.torque[c] - torque[c]).norm(), 0.0, tolerance * arm) << "clump " << c;
  }
}

TEST(ContactForces, BatchedPairLawMatchesTheScalarLawPairByPair) {
  expect_batched_law_matches_the_scalar_law(1.5, false);
}

TEST(ContactForces, BatchedPairLawOfASpherePackingMatchesTheScalarLaw) {
  expect_batched_law_matches_the_scalar_law(1.0, true);
}

} // namespace
} // namespace g0lab
