// The probe's conditioning options on a loose specimen prepared with friction, where the
// monotonic compression leaves contacts at the Coulomb limit: an isotropic unload-reload cycle
// and a rest at a smaller friction both lift contacts off the limit before the probe starts.
#include "../support/specimens.hpp"

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

const test::PreparedSpecimen& loose_specimen() {
  static const test::PreparedSpecimen prepared = [] {
    PreparationSettings prep;
    prep.friction = 0.5;
    prep.confining_pressure = 500e3;
    return test::prepared(test::generated_specimen(250, 1.5, 5), prep);
  }();
  return prepared;
}

struct Conditioned {
  MobilisedFriction at_start; // of the state the probe starts from
  ProbeResult result;
};

Conditioned probe_with(const ProbeConditioning& conditioning) {
  const test::PreparedSpecimen& p = loose_specimen();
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

TEST(ProbeConditioning, UnloadReloadAndASmallerRestFrictionLiftContactsOffTheLimit) {
  const Conditioned reference = probe_with({});
  // The case the options are for: the reference leaves a share of the contacts at the limit
  // (measured: 17 % within 0.1 % of it, 26 % within 1 %).
  ASSERT_GT(reference.at_start.fraction_near_limit[0], 0.05);

  // Unloading by 2 % shrinks every cap mu Fn, so the contacts at the limit slide back with it;
  // reloading raises Fn while their shear sticks, which takes them off the limit. The reload
  // also loads shears back towards the limit (a Mindlin contact retraces its loading branch), so
  // the 1 % band empties less than the 0.1 % one (measured 0.17 -> 0.07 and 0.26 -> 0.15).
  ProbeConditioning cycle;
  cycle.unload_fraction = 0.02;
  cycle.steps = 10000;
  const Conditioned unloaded = probe_with(cycle);
  EXPECT_NEAR(unloaded.result.conditioning.unloaded_stress, 0.98 * 500e3, 0.005 * 500e3);
  EXPECT_NEAR(unloaded.result.conditioning.reloaded_stress, 500e3, 0.005 * 500e3);
  EXPECT_LT(unloaded.at_start.fraction_near_limit[0],
            0.5 * reference.at_start.fraction_near_limit[0]);
  EXPECT_LT(unloaded.at_start.fraction_near_limit[1], reference.at_start.fraction_near_limit[1]);
  // A cycle this small is reversible for the packing (measured: e changed by 3e-5).
  EXPECT_LT(std::abs(unloaded.result.conditioning.void_ratio_change), 1e-3);

  // A rest at friction 0.4 caps every shear at 0.4 Fn, m <= 0.8 at the probe's 0.5, and the holds
  // at 0.5 that follow re-mobilise little of that (measured: none left within 5 %).
  ProbeConditioning rest;
  rest.rest_friction = 0.4;
  rest.steps = 10000;
  const Conditioned rested = probe_with(rest);
  EXPECT_NEAR(rested.result.conditioning.rested_stress, 500e3, 0.005 * 500e3);
  EXPECT_LT(rested.at_start.fraction_near_limit[2],
            0.1 * reference.at_start.fraction_near_limit[2]);
  // It changes the packing, though: at the smaller friction the loose specimen compacts a little
  // (measured: e by -0.0066 of 0.80).
  EXPECT_LT(rested.result.conditioning.void_ratio_change, 0.0);
  EXPECT_GT(rested.result.conditioning.void_ratio_change, -0.02);

  // Fewer contacts at the limit, a stiffer small-strain response.
  for (const Conditioned* c : {&unloaded, &rested})
    EXPECT_GT(c->result.levels.back().g0, reference.result.levels.back().g0);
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
