// Hertz-Mindlin laws against their formulas (DESIGN.md section 2), and the force kernel on
// hand-placed sphere pairs and sphere-wall contacts.
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"

#include "../support/specimens.hpp"
#include "../support/thread_runs.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

const Material glass{}; // G = 29 GPa, nu = 0.15

TEST(HertzNormal, ForceAndStiffnessFollowTheFormulas) {
  const double e_star = glass.effective_young(), r_star = 0.5e-3;
  for (double delta : {1e-9, 1e-7, 3e-6}) {
    const auto n = contact::hertz_normal(e_star, r_star, delta);
    EXPECT_NEAR(n.force, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(delta, 1.5),
                1e-12 * n.force);
    EXPECT_NEAR(n.contact_radius, std::sqrt(r_star * delta), 1e-15);
    // kn is the derivative of Fn: central difference with relative step 1e-5 (error ~1e-10).
    const double h = 1e-5 * delta;
    const double fd = (contact::hertz_normal(e_star, r_star, delta + h).force -
                       contact::hertz_normal(e_star, r_star, delta - h).force) /
                      (2 * h);
    EXPECT_NEAR(n.stiffness, fd, 1e-8 * fd);
  }
  EXPECT_EQ(contact::hertz_normal(e_star, r_star, -1e-9).force, 0.0);
}

TEST(MindlinStiffness, BothFormsOfDesignAgree) {
  // kt = 8 G* a equals 2 (3 G^2 (1 - nu) R_bar)^(1/3) Fn^(1/3) / (2 - nu), R_bar = 2 R*.
  const double g = glass.shear_modulus, nu = glass.poisson_ratio, r_star = 0.415e-3;
  for (double delta : {1e-8, 1e-6}) {
    const auto n = contact::hertz_normal(glass.effective_young(), r_star, delta);
    const double kt = contact::mindlin_stiffness(glass.effective_shear(), n.contact_radius);
    const double alt =
        2.0 * std::cbrt(3.0 * g * g * (1 - nu) * 2 * r_star) * std::cbrt(n.force) / (2 - nu);
    EXPECT_NEAR(kt, alt, 1e-10 * alt);
  }
}

TEST(MindlinUpdate, LinearLoadingThenCoulombCap) {
  const Vec3 t = Vec3::UnitX();
  const double kt = 2e6, fn = 1.0, mu = 0.5, du = 1.1e-8; // the cap falls between steps
  Vec3 shear = Vec3::Zero();
  for (int k = 1; k <= 40; ++k) {
    const auto u = contact::mindlin_update(shear, du * t, kt, mu, fn);
    shear = u.force;
    const double elastic = kt * du * k;
    if (elastic <= mu * fn) {
      EXPECT_NEAR(shear.dot(-t), elastic, 1e-12);
      EXPECT_FALSE(u.sliding);
    } else {
      EXPECT_NEAR(shear.norm(), mu * fn, 1e-15);
      EXPECT_TRUE(u.sliding);
    }
  }
  // Reversal unloads elastically from the cap.
  const auto back = contact::mindlin_update(shear, -du * t, kt, mu, fn);
  EXPECT_NEAR(back.force.norm(), mu * fn - kt * du, 1e-12);
  EXPECT_FALSE(back.sliding);
}

TEST(CarryShear, KeepsMagnitudeInTheNewTangentPlane) {
  const Vec3 old(1.0, 0.0, 0.0);
  const Vec3 n = Vec3(0.1, 0.0, 1.0).normalized();
  const Vec3 carried = contact::carry_shear(old, n, 0.0);
  EXPECT_NEAR(carried.norm(), 1.0, 1e-15);
  EXPECT_NEAR(carried.dot(n), 0.0, 1e-15);
  // A twist turns it about the normal.
  const Vec3 twisted = contact::carry_shear(Vec3::UnitX(), Vec3::UnitZ(), pi / 2);
  EXPECT_NEAR((twisted - Vec3::UnitY()).norm(), 0.0, 1e-15);
}

// Two sphere clumps far from the (inactive) walls.
Specimen two_spheres(double radius, const Vec3& a, const Vec3& b) {
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, radius));
  s.box = WallBox::cube(Vec3::Constant(-1.0), Vec3::Constant(1.0));
  for (auto& w : s.box.walls)
    w.active = false;
  s.add_clump(0, a, Quat::Identity());
  s.add_clump(0, b, Quat::Identity());
  return s;
}

TEST(ContactForces, TangentialLoadingOfAPressedPairFollowsMindlinUpToTheCap) {
  const double r = 1e-3, delta = 1e-6;
  Specimen s = two_spheres(r, Vec3::Zero(), Vec3(0, 0, 2 * r - delta));
  s.material.friction = 0.5;
  NeighborList list(1e-4);
  list.build(s);
  ContactForces forces;
  const auto normal = contact::hertz_normal(s.material.effective_young(), r / 2, delta);
  const double kt = contact::mindlin_stiffness(s.material.effective_shear(), normal.contact_radius);
  const double dt = 1e-7, speed = 1e-3; // clump 1 slides along +x relative to clump 0
  s.clumps.velocity[1] = Vec3(speed, 0, 0);
  for (int k = 1; k <= 200; ++k) {
    const auto stats = forces.compute(s, list, dt);
    ASSERT_EQ(stats.contacts, 1);
    const Vec3 f0 = s.clumps.force[0];
    EXPECT_NEAR(f0.z(), -normal.force, 1e-9 * normal.force);
    const double expected = std::min(kt * speed * dt * k, 0.5 * normal.force);
    EXPECT_NEAR(f0.x(), expected, 1e-9 * normal.force) << "step " << k;
    EXPECT_NEAR((s.clumps.force[0] + s.clumps.force[1]).norm(), 0.0, 1e-12);
    // The tangential force acts at the contact point: torque r x F about each centre.
    EXPECT_NEAR(s.clumps.torque[0].y(), (r - delta / 2) * f0.x(), 1e-9 * normal.force * r);
  }
}

TEST(ContactForces, SphereWallContactIsHertzWithTheSphereRadius) {
  const double r = 1e-3, delta = 2e-6;
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, r));
  s.box = WallBox::cube(Vec3::Zero(), Vec3::Constant(0.01));
  s.add_clump(0, Vec3(0.005, 0.005, r - delta), Quat::Identity());
  NeighborList list(1e-4);
  list.build(s);
  ContactForces forces;
  const auto stats = forces.compute(s, list, 1e-7);
  const auto expected = contact::hertz_normal(s.material.effective_young(), r, delta);
  EXPECT_EQ(stats.wall_contacts, 1);
  EXPECT_NEAR(s.clumps.force[0].z(), expected.force, 1e-12 * expected.force);
  EXPECT_NEAR(s.box.lower(2).force, expected.force, 1e-12 * expected.force);
  EXPECT_NEAR(s.box.lower(2).stiffness, expected.stiffness, 1e-12 * expected.stiffness);
  EXPECT_EQ(s.box.upper(2).force, 0.0);
}

// Each clump's shares are summed in the single-thread order on any thread count and any split
// of the rows: forces, torques, wall forces and histories are the same bits.
TEST(ContactForces, AnyThreadCountAndSplitGiveTheSameBits) {
  Specimen s = test::pressed_specimen(300, 1.5, 11);
  double lowest = 1.0; // the bottom wall is at z = 0
  for (std::size_t i = 0; i < s.spheres.size(); ++i)
    lowest = std::min(lowest, s.spheres.position[i].z() - s.spheres.radius[i]);
  for (auto& x : s.clumps.position)
    x.z() -= lowest + 0.2e-3; // the lowest subspheres press on the bottom wall
  s.update_sphere_positions();
  s.material.friction = 0.5;
  s.gravity = Vec3(0.0, 0.0, -9.81);
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    s.clumps.velocity[c] = Vec3(1e-3 * std::sin(c), 1e-3 * std::cos(c), 0.0);
    s.clumps.angular_velocity[c] = Vec3(std::cos(3.0 * c), 0.0, std::sin(5.0 * c));
  }
  const auto runs =
      test::forces_on_threads(s, {{1, {}}, {2, {}}, {2, {1.0, 4.0}}, {2, {4.0, 1.0}}, {3, {}}});
  // The skewed splits really moved the boundary.
  EXPECT_NE(runs[2].list.thread_rows(0, 2), runs[1].list.thread_rows(0, 2));
  EXPECT_NE(runs[3].list.thread_rows(0, 2), runs[1].list.thread_rows(0, 2));
  ASSERT_GT(runs[0].stats[0].contacts, 300);
  ASSERT_GT(runs[0].stats[0].wall_contacts, 10);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const auto& a = runs[0].specimen.clumps;
    const auto& b = runs[r].specimen.clumps;
    EXPECT_EQ(runs[r].stats[2].contacts, runs[0].stats[2].contacts);
    EXPECT_EQ(runs[r].stats[2].contact_force_sum, runs[0].stats[2].contact_force_sum)
        << "run " << r;
    for (std::size_t c = 0; c < s.clumps.size(); ++c) {
      EXPECT_EQ(a.force[c], b.force[c]) << "run " << r << ", clump " << c;
      EXPECT_EQ(a.torque[c], b.torque[c]) << "run " << r << ", clump " << c;
    }
    for (int w = 0; w < 6; ++w)
      EXPECT_EQ(runs[0].specimen.box.walls[w].force, runs[r].specimen.box.walls[w].force)
          << "run " << r;
    EXPECT_EQ(runs[0].list.shear, runs[r].list.shear) << "run " << r;
  }
}

} // namespace
} // namespace g0lab
