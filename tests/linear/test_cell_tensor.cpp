// The stiffness tensor of a periodic specimen by linear response: a simple cubic lattice against
// its analytic moduli, and a disordered packing against the dynamic probes of the same state.
#include "g0lab/linear/stiffness_solver.hpp"

#include "../support/lattice.hpp"
#include "../support/specimens.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/integrate/leapfrog.hpp"

#include <gtest/gtest.h>

namespace g0lab::linear {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;

// Every chain along an axis is a series of Hertz springs (C_aa = kn / s, no Poisson coupling);
// a shear of two axes shears both contact sets by gamma s / 2, so C_44.. = kt / (2 s) (without
// the geometric term: the dynamic probe's G_ab is this minus p0, PeriodicCell.SimpleShear...).
// The spheres are centres of symmetry, so relaxing them changes nothing: relaxed = affine.
TEST(CellTensor, SimpleCubicLatticeGivesItsAnalyticModuliRelaxedAndAffine) {
  Material material;
  material.friction = 0.5; // kt > 0
  const double radius = 1e-3, p0 = 500e3;
  Specimen s = test::periodic_simple_cubic_lattice(4, 5, 6, radius, p0, material);
  const auto g = test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  Mat6 expected = Mat6::Zero();
  for (int a = 0; a < 3; ++a) {
    expected(a, a) = g.stiffness / g.spacing;
    expected(a + 3, a + 3) = 0.5 * g.shear_stiffness / g.spacing;
  }
  StiffnessOptions options;
  options.skin = 1e-5;
  const CellTensor t = cell_tensor(s, options);
  EXPECT_EQ(t.contacts, 360u);
  // Rounding: the lattice's overlaps come from inverting Hertz (pow) to ~1e-15.
  EXPECT_LT((t.affine - expected).norm(), 1e-10 * expected.norm()) << t.affine;
  EXPECT_LT((t.relaxed - expected).norm(), 1e-10 * expected.norm()) << t.relaxed;
  const EngineeringConstants e = engineering_constants(t.relaxed);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(e.triaxial_g0[a] / g.g0(), 1.0, 1e-10); // the triaxial probe's kn / (2 s)
    EXPECT_NEAR(e.triaxial_nu0[a], 0.0, 1e-12);
  }
}

// The Coulomb limit in the tensor: the same lattice, rotation-locked, with every contact of the
// chains along x holding the full shear mu Fn along z (on the sphere at the contact's -x side
// along -z: each sphere's two such contacts cancel). The column of g_xz at the solve's strain
// -1e-6 loads those contacts further along their shear, so they slide and the shear follows
// mu dFn = 0: only the chains along z keep their Mindlin springs, C_55 = kt / (4 s). Every other
// column leaves them sticking (compression raises their cap; the shears g_yz, g_xy move them
// across their shear, which is neutral at vanishing strain), and the spheres, all equivalent,
// stay affine.
TEST(CellTensor, ChainsAtTheCoulombLimitSlideInTheColumnThatLoadsThem) {
  Material material;
  material.friction = 0.5;
  const double radius = 1e-3, p0 = 500e3;
  const int nx = 4, ny = 5, nz = 6;
  Specimen s = test::periodic_simple_cubic_lattice(nx, ny, nz, radius, p0, material);
  s.rotation_locked = true;
  const auto g = test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  const auto index = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int minus = index(i, j, k), plus = index((i + 1) % nx, j, k);
        const Vec3 on_minus = -material.friction * g.force * Vec3::UnitZ();
        s.pair_history.pair.push_back({std::min(minus, plus), std::max(minus, plus)});
        s.pair_history.shear.push_back(minus < plus ? on_minus : Vec3(-on_minus));
      }
  StiffnessOptions options;
  options.skin = 1e-5;
  const CellTensor t = cell_tensor(s, options);
  ASSERT_EQ(t.contacts, 360u);
  EXPECT_EQ(t.contacts_at_limit, 120u);
  EXPECT_TRUE(t.slip_converged);
  Mat6 expected = Mat6::Zero();
  for (int a = 0; a < 3; ++a) {
    expected(a, a) = g.stiffness / g.spacing;
    expected(a + 3, a + 3) = 0.5 * g.shear_stiffness / g.spacing;
  }
  EXPECT_LT((t.relaxed - expected).norm(), 1e-10 * expected.norm()) << t.relaxed;
  for (int j = 0; j < 6; ++j)
    EXPECT_EQ(t.sliding_contacts[j], j == 4 ? 120u : 0u) << j;
  expected(4, 4) = 0.25 * g.shear_stiffness / g.spacing;
  EXPECT_LT((t.coulomb - expected).norm(), 1e-10 * expected.norm()) << t.coulomb;
  // The tangent is exact here (the sliding contacts' shear stays at the cap): no path.
  EXPECT_EQ(t.followed, (std::array<bool, 6>{}));
}

TEST(CellTensor, AWalledSpecimenIsRefused) {
  const Specimen s = test::simple_cubic_lattice(3, 3, 3, 1e-3, 500e3, Material{});
  EXPECT_THROW(cell_tensor(s, StiffnessOptions{}), RunError);
}

} // namespace
} // namespace g0lab::linear
