// The dynamic probe on a random sphere packing: quasi-static (two rates agree within 1 %) and
// between the smooth and rough effective-medium values at its own CN and solid fraction.
#include "../support/specimens.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

// `particles` equal spheres (radius 1 mm) prepared frictionless at 300 kPa.
test::PreparedSpecimen dense_spheres(int particles) {
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, 1e-3));
  GenerationSettings g;
  g.particles = particles;
  g.seed = 21;
  generate_specimen(s, g);
  PreparationSettings prep;
  prep.friction = 0.0; // dense: the effective-medium bounds hold away from the isostatic limit
  prep.confining_pressure = 300e3;
  return test::prepared(std::move(s), prep);
}

const test::PreparedSpecimen& sphere_packing() {
  static const test::PreparedSpecimen packing = dense_spheres(400);
  return packing;
}

ProbeResult probe(double rate) {
  const test::PreparedSpecimen& p = sphere_packing();
  Specimen s = p.specimen; // each probe starts from the same prepared state
  ProbeSettings settings = test::probe_settings(p);
  settings.strain_rate = rate;
  return run_probe(s, settings, nullptr);
}

// Walton (1987) effective-medium shear moduli of a random packing of identical Hertz-Mindlin
// spheres at pressure p, solid fraction phi, coordination c: rough (no slip) and smooth
// (frictionless) contacts. A = (1/G - 1/(G+lambda))/(4 pi), B = (1/G + 1/(G+lambda))/(4 pi).
struct EffectiveMedium {
  double smooth, rough;
};
EffectiveMedium walton(const Material& m, double p, double phi, double c) {
  const double g = m.shear_modulus, lambda = 2 * g * m.poisson_ratio / (1 - 2 * m.poisson_ratio);
  const double a = (1 / g - 1 / (g + lambda)) / (4 * pi), b = (1 / g + 1 / (g + lambda)) / (4 * pi);
  const double k = std::cbrt(3 * phi * phi * c * c * p / (std::pow(pi, 4) * b * b)) / 6;
  return {0.6 * k, 0.6 * k * (5 * b + a) / (2 * b + a)};
}

TEST(Probe, RandomSpherePackingIsQuasiStaticAndWithinEffectiveMediumBounds) {
  const ProbeResult fast = probe(5e-4), slow = probe(2.5e-4);
  const double g_fast = fast.levels.back().g0, g_slow = slow.levels.back().g0;
  EXPECT_NEAR(g_fast, g_slow, 0.01 * g_slow);
  EXPECT_LE(fast.max_sliding_fraction, 0.01); // a small-strain probe: (almost) nothing slides
  EXPECT_GE(fast.curve.back().gamma - fast.curve.front().gamma, 1e-6 * 0.999);
  EXPECT_LT(fast.drift_rate, 5e-4 / 100);

  const test::PreparedSpecimen& p = sphere_packing();
  const auto m = measure_specimen(p.specimen, p.prep.skin);
  const auto emt = walton(p.specimen.material, m.mean_stress, m.solid_fraction, m.cn_sphere.raw);
  EXPECT_GT(g_slow, emt.smooth) << "CN " << m.cn_sphere.raw << ", phi " << m.solid_fraction;
  EXPECT_LT(g_slow, emt.rough) << "CN " << m.cn_sphere.raw << ", phi " << m.solid_fraction;
  const double nu = slow.levels.back().nu0;
  EXPECT_GT(nu, 0.0);
  EXPECT_LT(nu, 0.5);
}

TEST(Probe, FitRecoversSlopesOfASyntheticLinearCurve) {
  std::vector<ProbePoint> curve;
  const double g0 = 250e6, nu = 0.2;
  for (int k = 0; k <= 50; ++k) {
    ProbePoint p;
    p.strain[2] = 2e-8 * k;
    p.strain[0] = p.strain[1] = -nu * p.strain[2];
    p.gamma = p.strain[2] * (1 + nu);
    p.stress[2] = 500e3 + 2 * g0 * p.gamma;
    p.stress[0] = p.stress[1] = 500e3;
    curve.push_back(p);
  }
  const auto r = fit_probe(curve, 2, 1.0);
  EXPECT_NEAR(r.g0, g0, 1e-6 * g0);
  EXPECT_NEAR(r.nu0, nu, 1e-9);
  EXPECT_NEAR(r.g0_secant, g0, 1e-6 * g0);
}

// The creep guard: a specimen far from equilibrium (freshly generated, servo walls closing in at
// their full speed) is refused after max_holds holds when the study says so (probe.creep =
// "refuse"), with a message that names the way out.
TEST(Probe, CreepingSpecimenIsRefusedAfterMaxHoldsWhenAskedTo) {
  Specimen fresh;
  fresh.templates.push_back(shape::collinear_template(1.0, 1, 1e-3));
  GenerationSettings g;
  g.particles = 50;
  generate_specimen(fresh, g);
  ProbeSettings settings;
  settings.confining_pressure = 100e3;
  settings.time_step = preparation_step_rule(fresh, PreparationSettings{}).cap;
  settings.hold_steps = 200;
  settings.max_holds = 2;
  settings.probe_creeping = false;
  try {
    run_probe(fresh, settings, nullptr);
    FAIL() << "a creeping specimen was probed";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("after 3 holds of 200 steps"), std::string::npos) << what;
    EXPECT_NE(what.find("probe.max_holds, --max-holds"), std::string::npos) << what;
  }
}

// A specimen that still creeps after max_holds is probed as it is, with the creep's gamma rate
// over the probe's as the uncertainty of its G0. Here a guard far stricter than any servo jitter
// (a margin of 1e12) makes a settled packing of 100 spheres "creep" at the jitter's rate, of
// order 1e-7 1/s: an uncertainty of order 1e-4.
TEST(Probe, ASpecimenStillCreepingAfterItsHoldsIsProbedWithTheCreepAsItsUncertainty) {
  const test::PreparedSpecimen p = dense_spheres(100);
  Specimen s = p.specimen;
  ProbeSettings settings = test::probe_settings(p);
  settings.creep_margin = 1e12;
  settings.max_holds = 1;
  const ProbeResult r = run_probe(s, settings, nullptr);
  EXPECT_TRUE(r.crept);
  EXPECT_EQ(r.holds, 2);
  double largest = 0.0;
  for (const double rate : r.drift_rates)
    largest = std::max(largest, std::abs(rate));
  EXPECT_EQ(largest, r.drift_rate);
  EXPECT_GT(r.drift_rate, 0.0);
  EXPECT_LT(r.drift_rate, 1e-5);
  // gamma along z: the axial drift less the lateral ones' mean, over the probe's own gamma rate.
  const auto& d = r.drift_rates;
  const ProbePoint &first = r.curve.front(), &last = r.curve.back();
  const double expected = std::abs((d[2] - 0.5 * (d[0] + d[1])) /
                                   ((last.gamma - first.gamma) / (last.time - first.time)));
  EXPECT_DOUBLE_EQ(r.creep_uncertainty, expected);
  EXPECT_GT(r.creep_uncertainty, 0.0);
  EXPECT_LT(r.creep_uncertainty, 0.01);
  // The fit is the probe's own: nothing is subtracted.
  EXPECT_EQ(r.levels.back().g0, fit_probe(r.curve, settings.axis, settings.gamma_levels.back()).g0);
}

// The drift over a window of holds against an analytical bound. The walls follow a creep at
// rate r plus a jitter A sin(w t) (the servo's). The least-squares slope of any |y| <= A over a
// window T errs by at most A sum|t - t_mean| / sum (t - t_mean)^2 = 3 A / T, so one hold may
// read the jitter as a rate up to 3 A / T_hold, a window of four holds only a quarter of that.
TEST(Probe, DriftOverAWindowOfHoldsSeesThroughTheServoJitter) {
  const double hold = 3.5e-3, dt = 3.5e-7, jitter = 3e-9, omega = 2.0 * pi / 1.3e-3;
  const double length0 = 0.04;
  for (const double creep : {0.0, 1e-6}) {
    Specimen specimen;
    WallBox& box = specimen.box;
    box = WallBox::cube(Vec3::Zero(), Vec3::Constant(length0));
    DriftRecord record(specimen, 4);
    double one_hold = 0.0;
    for (int h = 0; h < 6; ++h) {
      record.start_hold();
      for (int k = 0; k < 1000; ++k) {
        const double t = (h * 1000 + k) * 10 * dt;
        for (int a = 0; a < 3; ++a)
          box.upper(a).position = length0 * (1.0 - creep * t - jitter * std::sin(omega * t + a));
        record.add(t, specimen);
      }
      if (h == 0)
        one_hold = record.rate();
    }
    EXPECT_LE(std::abs(record.rate() - creep), 3.0 * jitter / (4.0 * hold)) << "creep " << creep;
    if (creep == 0.0) {
      EXPECT_GT(one_hold, 1e-7) << "one hold reads the jitter as a rate";
    }
  }
}

} // namespace
} // namespace g0lab
