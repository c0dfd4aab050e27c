// The probe's conditioning options on a loose specimen prepared with friction, where the
// monotonic compression leaves contacts at the Coulomb limit: an isotropic unload-reload cycle
// and a rest at a smaller friction both lift contacts off the limit before the probe starts.
#include "../support/specimens.hpp"

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace g0lab {
namespace {

// One realization is an anecdote: how far a cycle or a rest lifts contacts off the limit, and
// how much the rest compacts, vary from one 250-clump specimen to the next (below, the spread
// measured over seeds 5 to 10), so the checks are on the means of three.
constexpr int realizations = 3;

test::PreparedSpecimen loose_specimen(int seed) {
  PreparationSettings prep;
  prep.friction = 0.5;
  prep.confining_pressure = 500e3;
  return test::prepared(test::generated_specimen(250, 1.5, seed), prep);
}

struct Conditioned {
  MobilisedFriction at_start; // of the state the probe starts from
  ProbeResult result;
};

Conditioned probe_with(const test::PreparedSpecimen& p, const ProbeConditioning& conditioning) {
  Specimen s = p.specimen;
  ProbeSettings settings = test::probe_settings(p);
  settings.gamma_levels = {1e-7}; // only the state it starts from is looked at
  settings.conditioning = conditioning;
  Conditioned c;
  c.result = run_probe(s, settings, nullptr, [&](const Specimen& held) {
    c.at_start = measure_mobilised_friction(held, settings.skin);
  });
  return c;
}

// The mean over the realizations of one measure of a conditioned start.
struct Means {
  std::array<double, 3> near_limit{}; // fraction of contacts within 0.1 %, 1 %, 5 % of mu Fn
  double void_ratio_change = 0.0, g0 = 0.0;
  void add(const Conditioned& c, double e_change) {
    for (int band = 0; band < 3; ++band)
      near_limit[band] += c.at_start.fraction_near_limit[band] / realizations;
    void_ratio_change += e_change / realizations;
    g0 += c.result.levels.back().g0 / realizations;
  }
};

TEST(ProbeConditioning, UnloadReloadAndASmallerRestFrictionLiftContactsOffTheLimit) {
  ProbeConditioning cycle;
  cycle.unload_fraction = 0.02;
  cycle.steps = 10000;
  ProbeConditioning rest;
  rest.rest_friction = 0.4;
  rest.steps = 10000;
  Means reference, unloaded, rested;
  double rested_stress = 0.0;
  for (int seed = 5; seed < 5 + realizations; ++seed) {
    const test::PreparedSpecimen p = loose_specimen(seed);
    const Conditioned plain = probe_with(p, {});
    reference.add(plain, 0.0);
    const Conditioned cycled = probe_with(p, cycle);
    EXPECT_NEAR(cycled.result.conditioning.unloaded_stress, 0.98 * 500e3, 0.005 * 500e3);
    EXPECT_NEAR(cycled.result.conditioning.reloaded_stress, 500e3, 0.005 * 500e3);
    unloaded.add(cycled, cycled.result.conditioning.void_ratio_change);
    const Conditioned held = probe_with(p, rest);
    rested_stress += held.result.conditioning.rested_stress / realizations;
    rested.add(held, held.result.conditioning.void_ratio_change);
  }
  // The case the options are for: the plain probe starts with a share of the contacts at the
  // limit (measured, seeds 5 to 10: 9 to 26 % within 0.1 % of it, 15 to 33 % within 1 %).
  ASSERT_GT(reference.near_limit[0], 0.05);

  // Unloading by 2 % shrinks every cap mu Fn, so the contacts at the limit slide back with it;
  // reloading raises Fn while their shear sticks, which takes them off the limit. The reload
  // also loads shears back towards the limit (a Mindlin contact retraces its loading branch), so
  // the 1 % band empties less than the 0.1 % one (measured, per seed: the 0.1 % band to 0.15 to
  // 0.69 of its plain share, the 1 % band to 0.25 to 0.81).
  EXPECT_LT(unloaded.near_limit[0], 0.5 * reference.near_limit[0]);
  EXPECT_LT(unloaded.near_limit[1], reference.near_limit[1]);
  // A cycle this small is reversible for the packing (measured: e changed by 2e-5 to 1.2e-3).
  EXPECT_LT(std::abs(unloaded.void_ratio_change), 1e-3);

  // A rest at friction 0.4 caps every shear at 0.4 Fn, m <= 0.8 at the probe's 0.5, and the holds
  // at 0.5 that follow re-mobilise little of that (measured: none to 6 % of the contacts within
  // 5 %, against 23 to 39 % in the plain start).
  EXPECT_LT(rested.near_limit[2], 0.1 * reference.near_limit[2]);
  // The servo holds the stress through the rest; a specimen still compacting at its end lags
  // (measured: seed 7, e by -0.088, ended at 495.5 kPa; seeds 5, 6 and 8 to 10 within 0.5 %).
  EXPECT_NEAR(rested_stress, 500e3, 0.005 * 500e3);
  // It changes the packing, though: at the smaller friction the loose specimen (e about 0.8)
  // compacts by a few per cent (measured: e by -0.014 to -0.088).
  EXPECT_LT(rested.void_ratio_change, 0.0);
  EXPECT_GT(rested.void_ratio_change, -0.1);

  // Fewer contacts at the limit, a stiffer small-strain response.
  for (const Means* m : {&unloaded, &rested})
    EXPECT_GT(m->g0, reference.g0);
}

TEST(ProbeConditioning, ARestFrictionNotBelowTheProbesIsRefused) {
  ProbeConditioning rest;
  rest.rest_friction = 0.5;
  try {
    check_conditioning(rest, 0.5);
    FAIL() << "a rest friction equal to the specimen's was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probe.rest_friction"), std::string::npos) << e.what();
  }
  ProbeConditioning cycle;
  cycle.unload_fraction = 0.6;
  EXPECT_THROW(check_conditioning(cycle, 0.5), InputError);
  EXPECT_NO_THROW(check_conditioning({}, 0.0)); // off: nothing to check, even frictionless
}

} // namespace
} // namespace g0lab
