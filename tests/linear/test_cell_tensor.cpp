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
  const CellTensor t = cell_tensor(s, 1e-5);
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

TEST(CellTensor, AWalledSpecimenIsRefused) {
  const Specimen s = test::simple_cubic_lattice(3, 3, 3, 1e-3, 500e3, Material{});
  EXPECT_THROW(cell_tensor(s, 1e-5), RunError);
}

} // namespace
} // namespace g0lab::linear
