// The linear-response solve and the dynamic probe on the same prepared specimen (DESIGN.md
// section 3: they must agree). Dense AR 1.5 clumps, where no contact is at the Coulomb limit.
#include "../support/specimens.hpp"

#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

#include <gtest/gtest.h>

namespace g0lab {
namespace {

TEST(LinearVersusProbe, DenseClumpSpecimenAgreesWithinTwoPercent) {
  Specimen s = test::generated_specimen(250, 1.5, 4);
  PreparationSettings prep;
  prep.friction = 0.0;
  prep.confining_pressure = 500e3;
  const double dt = prepare_specimen(s, prep, nullptr).time_step;

  linear::StiffnessOptions options;
  options.axes = {2};
  options.skin = prep.skin;
  const auto linear_report = linear::stiffness_report(s, options);

  ProbeSettings settings;
  settings.confining_pressure = prep.confining_pressure;
  settings.time_step = dt;
  settings.skin = prep.skin;
  settings.servo = prep.servo;
  Specimen probed = s;
  const auto dynamic = run_probe(probed, settings, nullptr).levels.back();

  const double g_linear = linear_report["G0_MPa"].get<double>() * 1e6;
  EXPECT_NEAR(dynamic.g0 / g_linear, 1.0, 0.02);
  EXPECT_NEAR(dynamic.nu0, linear_report["nu0"].get<double>(), 0.02);
}

} // namespace
} // namespace g0lab
