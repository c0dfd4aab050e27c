// The linear-response solve and the dynamic probe on the same prepared specimen (DESIGN.md
// section 3: they must agree, issue target: G0 within 2 %, nu0 within 0.02). Dense AR 1.5 clumps
// (no contact at the Coulomb limit) and loose ones prepared with friction, where contacts reach
// the limit during the probe and only the followed path agrees.
#include "../support/specimens.hpp"

#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

struct Comparison {
  nlohmann::json linear;
  LevelResult dynamic;
};

Comparison probe_both_ways(double preparation_friction, int seed) {
  Specimen s = test::generated_specimen(250, 1.5, seed);
  PreparationSettings prep;
  prep.friction = preparation_friction;
  prep.confining_pressure = 500e3;
  const double dt = prepare_specimen(s, prep, nullptr).time_step;

  ProbeSettings settings;
  settings.confining_pressure = prep.confining_pressure;
  settings.time_step = dt;
  settings.skin = prep.skin;
  settings.servo = prep.servo;
  Specimen held; // as the study does: the linear solve measures the state the probe starts from
  Comparison c;
  c.dynamic =
      run_probe(s, settings, nullptr, [&](const Specimen& state) { held = state; }).levels.back();
  linear::StiffnessOptions options;
  options.axes = {2};
  options.skin = prep.skin;
  c.linear = linear::stiffness_report(held, options);
  return c;
}

TEST(LinearVersusProbe, DenseClumpSpecimenAgreesWithinTwoPercent) {
  const Comparison c = probe_both_ways(0.0, 4);
  EXPECT_NEAR(c.dynamic.g0 / (c.linear["G0_MPa"].get<double>() * 1e6), 1.0, 0.02);
  EXPECT_NEAR(c.dynamic.nu0, c.linear["nu0"].get<double>(), 0.02);
}

TEST(LinearVersusProbe, LooseClumpSpecimenAgreesAlongTheFollowedPath) {
  const Comparison c = probe_both_ways(0.5, 5);
  const auto& z = c.linear["z"];
  EXPECT_GT(z["contacts_reaching_limit"].get<int>(), 0); // the case the path is for
  EXPECT_EQ(z["path_increments"], linear::StiffnessOptions{}.path_steps);
  EXPECT_NEAR(c.dynamic.g0 / (z["G0_MPa"].get<double>() * 1e6), 1.0, 0.02);
  EXPECT_NEAR(c.dynamic.nu0, z["nu0"].get<double>(), 0.02);
  EXPECT_NEAR(c.dynamic.g0_secant / (z["G0_secant_MPa"].get<double>() * 1e6), 1.0, 0.02);
}

} // namespace
} // namespace g0lab
