// The dynamic probe against the analytical answer of a simple cubic lattice of equal spheres
// under isotropic pressure: every contact lies along an axis, so nu0 = 0 and the axial probe sees
// chains of Hertz springs (sphere-sphere kn inside, the stiffer sphere-wall kn at both ends).
#include "../support/lattice.hpp"

#include "g0lab/integrate/leapfrog.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

TEST(ProbeLattice, SimpleCubicLatticeGivesTheAnalyticalG0AndZeroPoisson) {
  const double radius = 1e-3, p0 = 500e3;
  const int nx = 4, ny = 3, nz = 5;
  Specimen s = test::simple_cubic_lattice(nx, ny, nz, radius, p0, Material{});
  ProbeSettings settings;
  settings.confining_pressure = p0;
  settings.time_step = 0.25 * rayleigh_time_step(s);
  settings.strain_rate = 2e-3; // a 5-sphere chain: wave transit ~1e-5 s, probe ~5e-4 s
  const ProbeResult r = run_probe(s, settings, nullptr);
  const double expected = test::simple_cubic_g0(nx, ny, nz, radius, p0, Material{});
  // 1 %: the tolerance; the residual is the dynamic lag of a finite probe rate.
  EXPECT_NEAR(r.levels.back().g0 / expected, 1.0, 0.01);
  EXPECT_LT(std::abs(r.levels.back().nu0), 0.01);
  EXPECT_EQ(r.max_sliding_fraction, 0.0);
}

} // namespace
} // namespace g0lab
