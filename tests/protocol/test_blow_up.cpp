// A state that blows up stops the run at the step where it appears, naming the body and the
// quantity; a preparation that blows up writes no result.
#include "../support/errors.hpp"
#include "../support/specimens.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace g0lab {
namespace {

// The error of the first step after `spoil` changed the state, or "" if none came.
std::string error_after(const std::function<void(Specimen&)>& spoil, std::int64_t* step = nullptr) {
  Specimen s = test::generated_specimen(60, 1.5, 2);
  Simulation sim(s, 0.1e-3, 2e-7);
  sim.drives = servo_all(100e3);
  sim.run(50);
  spoil(s);
  const std::string what = test::message_of<RunError>([&] { sim.step(); });
  if (step)
    *step = s.step;
  return what;
}

TEST(BlowUp, ANonFiniteVelocityStopsTheRunAtThatStepNamingTheClump) {
  std::int64_t step = 0;
  const std::string what = error_after(
      [](Specimen& s) { s.clumps.velocity[17][1] = std::numeric_limits<double>::quiet_NaN(); },
      &step);
  EXPECT_EQ(step, 51);
  EXPECT_NE(what.find("step 51: clump 17 has a non-finite position"), std::string::npos) << what;
  EXPECT_NE(what.find("nothing is written"), std::string::npos) << what;
}

TEST(BlowUp, AnInfinitePositionAndANonFiniteWallAreNamed) {
  EXPECT_NE(error_after([](Specimen& s) {
              s.clumps.position[3][0] = std::numeric_limits<double>::infinity();
            }).find("clump 3 has a non-finite position"),
            std::string::npos);
  EXPECT_NE(error_after([](Specimen& s) {
              s.box.walls[5].position = std::numeric_limits<double>::quiet_NaN();
            }).find("wall z+ has a non-finite position"),
            std::string::npos);
}

TEST(BlowUp, AClumpFarOutsideTheWallsIsARunaway) {
  const std::string what = error_after([](Specimen& s) {
    s.clumps.position[8][2] = s.box.upper(2).position + 0.01; // 10 mm: five times its size
    s.update_sphere_positions();
  });
  EXPECT_NE(what.find("clump 8 at"), std::string::npos) << what;
  EXPECT_NE(what.find("beyond the walls"), std::string::npos) << what;
  // Touching a wall, or an overlap of a fraction of its size, is a contact, not a runaway.
  EXPECT_EQ(error_after([](Specimen& s) {
              s.clumps.position[8][2] = s.box.upper(2).position;
              s.update_sphere_positions();
            }),
            "");
}

} // namespace
} // namespace g0lab
