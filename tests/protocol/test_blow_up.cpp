// A state that blows up stops the run by the next check (every 32 steps, and on measuring
// steps), naming the body and the quantity; a preparation that blows up writes no result.
#include "../support/errors.hpp"
#include "../support/specimens.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace g0lab {
namespace {

// The error after `spoil` changed the state, or "" if none came: of the next step when it
// measures (every measuring step is checked), else within one check interval.
std::string error_after(const std::function<void(Specimen&)>& spoil, std::int64_t* step = nullptr,
                        bool measuring = true) {
  Specimen s = test::generated_specimen(60, 1.5, 2);
  Simulation sim(s, 0.1e-3, 2e-7);
  sim.drives = servo_all(100e3);
  sim.run(50);
  spoil(s);
  std::string what;
  for (std::int64_t k = 0; k < (measuring ? 1 : Simulation::check_interval_steps) && what.empty();
       ++k)
    what = test::message_of<RunError>([&] { sim.step(measuring); });
  if (step)
    *step = s.step;
  return what;
}

TEST(BlowUp, ANonFiniteVelocityStopsTheRunAtTheNextCheckNamingTheClump) {
  const auto nan_velocity = [](Specimen& s) {
    s.clumps.velocity[17][1] = std::numeric_limits<double>::quiet_NaN();
  };
  std::int64_t step = 0;
  const std::string what = error_after(nan_velocity, &step);
  EXPECT_EQ(step, 51); // a measuring step is checked
  EXPECT_NE(what.find("by step 51: clump 17 has a non-finite position"), std::string::npos) << what;
  EXPECT_NE(what.find("nothing is written"), std::string::npos) << what;
  // Between measuring steps, the next check in the interval finds it.
  EXPECT_NE(error_after(nan_velocity, &step, false).find("by step 64: clump 17"),
            std::string::npos);
  EXPECT_EQ(step, 64);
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
