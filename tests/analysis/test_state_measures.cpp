// Coordination numbers, fabric and stresses of hand-built configurations with known answers.
#include "g0lab/analysis/orientation.hpp"
#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

// Two AR 1.25 clumps side by side along y, both long axes on x, overlapping at all five
// subsphere pairs; a third clump touching the second end-on along x at one subsphere; a fourth
// far away (a rattler). Walls far away and inactive.
Specimen hand_built() {
  Specimen s;
  s.templates.push_back(shape::protocol_template(1.25));
  s.box = WallBox::cube(Vec3::Constant(-0.1), Vec3::Constant(0.1));
  for (auto& w : s.box.walls)
    w.active = false;
  const auto& t = s.templates[0];
  const double r = t.sphere_radii[0];
  const double half_length = t.sphere_centres.back().x() + r;
  s.add_clump(0, Vec3(0, 0, 0), Quat::Identity());
  s.add_clump(0, Vec3(0, 2 * r - 1e-6, 0), Quat::Identity());
  s.add_clump(0, Vec3(2 * half_length - 1e-6, 2 * r - 1e-6, 0), Quat::Identity());
  s.add_clump(0, Vec3(0.05, 0.05, 0.05), Quat::Identity());
  return s;
}

TEST(StateMeasures, CoordinationNumbersCountPairsSpheresAndRattlers) {
  const Specimen s = hand_built();
  NeighborList list(1e-4);
  list.build(s);
  const auto m = measure_state(s, list);
  // Clump pairs: (0,1) and (1,2). Subsphere contacts: 5 between 0 and 1, 1 between 1 and 2.
  EXPECT_EQ(m.cn_particle.contacts, 2);
  EXPECT_EQ(m.cn_sphere.contacts, 6);
  EXPECT_DOUBLE_EQ(m.cn_particle.raw, 2.0 * 2 / 4);
  EXPECT_DOUBLE_EQ(m.cn_sphere.raw, 2.0 * 6 / 4);
  // Particle contacts per clump 1, 2, 1, 0: N0 = 1, N1 = 2; Thornton (2C - N1)/(N - N0 - N1).
  EXPECT_EQ(m.cn_particle.n0, 1);
  EXPECT_EQ(m.cn_particle.n1, 2);
  EXPECT_DOUBLE_EQ(m.cn_particle.mechanical, (2.0 * 2 - 2) / (4 - 1 - 2));
  // Sphere contacts per clump 5, 6, 1, 0: N0 = 1, N1 = 1.
  EXPECT_EQ(m.cn_sphere.n0, 1);
  EXPECT_EQ(m.cn_sphere.n1, 1);
  EXPECT_DOUBLE_EQ(m.cn_sphere.mechanical, (2.0 * 6 - 1) / (4 - 1 - 1));
  // Normals: five along y, one along x.
  EXPECT_NEAR(m.contact_normal_fabric(1, 1), 5.0 / 6.0, 1e-9);
  EXPECT_NEAR(m.contact_normal_fabric(0, 0), 1.0 / 6.0, 1e-9);
  // All long axes on x: orientation fabric diag(1, 0, 0), deviatoric intensity 1.
  EXPECT_NEAR(m.orientation_fabric(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(deviatoric_intensity(m.orientation_fabric), 1.0, 1e-12);
  EXPECT_NEAR(deviatoric_intensity(Mat3::Identity() / 3.0), 0.0, 1e-15);
}

TEST(StateMeasures, LoveWeberStressOfOnePairIsForceTimesBranchOverVolume) {
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, 1e-3));
  s.box = WallBox::cube(Vec3::Constant(-0.01), Vec3::Constant(0.01));
  for (auto& w : s.box.walls)
    w.active = false;
  const double delta = 1e-6, l = 2e-3 - delta;
  s.add_clump(0, Vec3::Zero(), Quat::Identity());
  s.add_clump(0, Vec3(0, 0, l), Quat::Identity());
  NeighborList list(1e-4);
  list.build(s);
  const auto m = measure_state(s, list);
  const double fn = contact::hertz_normal(s.material.effective_young(), 0.5e-3, delta).force;
  EXPECT_NEAR(m.love_weber(2, 2), fn * l / s.box.volume(), 1e-12 * fn * l / s.box.volume());
  EXPECT_NEAR(m.love_weber(0, 0), 0.0, 1e-20);
}

TEST(Orientation, HistogramsOfKnownAxes) {
  Specimen s;
  s.templates.push_back(shape::protocol_template(1.5));
  const double deg = pi / 180;
  for (double a : {5.0, 35.0, 35.0, 89.0}) // angles in the x-z plane, above +x
    s.add_clump(0, Vec3::Zero(), Quat(Eigen::AngleAxisd(-a * deg, Vec3::UnitY())));
  s.add_clump(0, Vec3::Zero(), Quat(Eigen::AngleAxisd(-145.0 * deg, Vec3::UnitY()))); // 145 deg
  const auto h = orientation_histogram(s);
  ASSERT_EQ(h.angle_to_x.size(), 9u);
  ASSERT_EQ(h.xz_projection.size(), 18u);
  EXPECT_EQ(h.angle_to_x[0], 1);
  EXPECT_EQ(h.angle_to_x[3], 3); // 35, 35 and the 145-degree axis (35 degrees from -x)
  EXPECT_EQ(h.angle_to_x[8], 1);
  EXPECT_EQ(h.xz_projection[0], 1);
  EXPECT_EQ(h.xz_projection[3], 2);
  EXPECT_EQ(h.xz_projection[8], 1);
  EXPECT_EQ(h.xz_projection[14], 1);
}

} // namespace
} // namespace g0lab
