// Generation and the isotropic compression protocol on small specimens.
#include "../support/specimens.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace g0lab {
namespace {

using test::generated_specimen;

TEST(Generation, PlacesClumpsWithoutOverlapInsideTheWalls) {
  const Specimen s = generated_specimen(300, 2.0, 11);
  EXPECT_EQ(s.clumps.size(), 300u);
  EXPECT_NEAR(s.solid_volume() / s.box.volume(), 0.25, 1e-12);
  NeighborList list(0.0);
  list.build(s);
  EXPECT_TRUE(touching_contacts(s, list).empty());
}

TEST(Generation, DepositionAngleSetsEveryLongAxis) {
  const double angle = 30.0 * pi / 180.0;
  const Specimen s = generated_specimen(100, 1.5, 2, angle);
  for (const Quat& q : s.clumps.orientation) {
    const Vec3 axis = q * Vec3::UnitX();
    EXPECT_NEAR((axis - Vec3(std::cos(angle), 0, std::sin(angle))).norm(), 0.0, 1e-12);
  }
}

TEST(Generation, AnImpossibleRequestFailsWithTheKeyToChange) {
  Specimen s;
  s.templates.push_back(shape::protocol_template(2.5));
  GenerationSettings g;
  g.particles = 500;
  g.initial_solid_fraction = 0.45;
  g.attempts_per_clump = 2000;
  try {
    generate_specimen(s, g);
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("specimen.initial_solid_fraction"), std::string::npos);
  }
}

TEST(Preparation, SmallFrictionalSpecimenReachesTheCriteria) {
  Specimen s = generated_specimen(250, 1.5, 5);
  PreparationSettings p;
  p.friction = 0.3;
  p.confining_pressure = 200e3;
  const auto result = prepare_specimen(s, p, nullptr);
  ASSERT_EQ(result.stages.size(), 4u);
  EXPECT_EQ(result.stages.back().name, "rest");
  EXPECT_GE(result.stages.back().steps, p.rest_steps);
  EXPECT_LT(result.stages.back().unbalanced_ratio, p.equilibrium_ratio);
  EXPECT_EQ(s.material.friction, p.probe_friction);
  EXPECT_FALSE(s.rotation_locked);
  const auto m = measure_specimen(s, p.skin);
  for (double sigma : m.wall_stress)
    EXPECT_NEAR(sigma, 200e3, 0.005 * 200e3);
  // The Love-Weber stress of the contact forces is an independent measure of the same state:
  // in equilibrium it equals the wall stress (only the unbalanced forces separate them).
  EXPECT_NEAR(m.love_weber.trace() / 3, m.mean_stress, 0.005 * m.mean_stress);
  EXPECT_GT(m.cn_particle.raw, 3.0);
  EXPECT_GT(m.cn_sphere.raw, m.cn_particle.raw); // some clump pairs touch at two subspheres
  EXPECT_GT(m.void_ratio, 0.4);
  EXPECT_LT(m.void_ratio, 1.2);

  // The stored state is lossless: reloading it and stepping on matches stepping on directly.
  const auto file = std::filesystem::temp_directory_path() / "g0lab_test_specimen";
  io::save_specimen(s, file);
  Specimen copy = io::load_specimen(file);
  std::filesystem::remove(file);
  const double dt = preparation_step_rule(s, p).cap;
  Simulation a(s, p.skin, dt), b(copy, p.skin, dt);
  a.drives = b.drives = servo_all(200e3);
  a.run(300);
  b.run(300);
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    ASSERT_EQ(s.clumps.position[c], copy.clumps.position[c]);
    ASSERT_EQ(s.clumps.angular_velocity[c], copy.clumps.angular_velocity[c]);
  }
}

// The same state gives the same file byte for byte, whatever the padding bytes inside its walls
// hold (they were written uninitialised, so two identical runs wrote different files).
TEST(Preparation, TheSameStateGivesTheSameSpecimenFile) {
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    Specimen s = generated_specimen(20, 1.5, 4);
    for (Wall& wall : s.box.walls) {
      const Wall fields = wall;
      std::memset(static_cast<void*>(&wall), k == 0 ? 0x00 : 0xAB, sizeof(Wall));
      wall.axis = fields.axis;
      wall.side = fields.side;
      wall.position = fields.position;
      wall.velocity = fields.velocity;
      wall.active = fields.active;
      wall.force = fields.force;
      wall.stiffness = fields.stiffness;
      wall.contacts = fields.contacts;
    }
    const auto file = std::filesystem::temp_directory_path() / "g0lab_test_padding";
    io::save_specimen(s, file);
    std::ifstream in(file, std::ios::binary);
    bytes[k].assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(file);
  }
  ASSERT_FALSE(bytes[0].empty());
  EXPECT_TRUE(bytes[0] == bytes[1]);
}

std::string specimen_bytes(const Specimen& s) {
  const auto file = std::filesystem::temp_directory_path() / "g0lab_test_bytes";
  io::save_specimen(s, file);
  std::ifstream in(file, std::ios::binary);
  std::string bytes(std::istreambuf_iterator<char>(in), {});
  std::filesystem::remove(file);
  return bytes;
}

// A preparation interrupted in stage `stage` (1 or 2) and resumed from the checkpoint (through
// the specimen file) ends with the same specimen file, byte for byte, as one never interrupted.
// `saved_step`: the leapfrog's step the checkpoint was saved with.
// `periodic`: in a periodic cell (by the damped servo: FIRE relaxes walls only).
void expect_resumed_run_ends_bit_for_bit(int particles, double friction, std::size_t stage,
                                         double pressure = 200e3, double* saved_step = nullptr,
                                         bool periodic = false) {
  PreparationSettings p;
  p.method = periodic ? PreparationMethod::servo : PreparationMethod::fire;
  p.friction = friction;
  p.confining_pressure = pressure;
  p.rest_steps = 2000;
  const auto generated_specimen = [&](int n, double aspect_ratio, std::uint64_t seed) {
    return test::generated_specimen(n, aspect_ratio, seed, std::nullopt, periodic);
  };
  Specimen whole = generated_specimen(particles, 1.5, 8);
  const PreparationResult uninterrupted = prepare_specimen(whole, p, nullptr);
  EXPECT_EQ(uninterrupted.stages[0].fire, friction == 0.0 && !periodic);

  struct Interrupted {};
  Specimen s = generated_specimen(particles, 1.5, 8);
  std::string saved_state;
  PreparationProgress saved;
  PreparationCheckpoints checkpoints;
  checkpoints.interval_s = 0.0; // before every rebuild
  checkpoints.save = [&](const Specimen& state, const PreparationProgress& progress) {
    if (progress.finished.size() == stage - 1 && progress.steps > 1000) {
      saved_state = specimen_bytes(state);
      saved = progress;
      throw Interrupted{};
    }
  };
  EXPECT_THROW(prepare_specimen(s, p, nullptr, checkpoints), Interrupted);
  ASSERT_EQ(saved.finished.size(), stage - 1);

  const auto file = std::filesystem::temp_directory_path() / "g0lab_test_checkpoint";
  std::ofstream(file, std::ios::binary) << saved_state;
  Specimen resumed = io::load_specimen(file);
  std::filesystem::remove(file);
  const PreparationResult result = prepare_specimen(resumed, p, nullptr, {}, saved);
  EXPECT_EQ(result.steps, uninterrupted.steps);
  ASSERT_EQ(result.stages.size(), uninterrupted.stages.size());
  for (std::size_t k = 0; k < result.stages.size(); ++k) {
    EXPECT_EQ(result.stages[k].name, uninterrupted.stages[k].name);
    EXPECT_EQ(result.stages[k].steps, uninterrupted.stages[k].steps);
    EXPECT_EQ(result.stages[k].fire, uninterrupted.stages[k].fire);
  }
  EXPECT_TRUE(specimen_bytes(resumed) == specimen_bytes(whole));
  EXPECT_EQ(result.time_step, uninterrupted.time_step);
  if (saved_step)
    *saved_step = saved.time_step;
}

TEST(Preparation, ResumedFromACheckpointEndsBitForBit) {
  expect_resumed_run_ends_bit_for_bit(120, 0.3, 2);
}

// Frictionless: the first stage relaxes by FIRE, whose step length and mixing the checkpoint
// carries.
TEST(Preparation, ResumedInTheMiddleOfAFireStageEndsBitForBit) {
  expect_resumed_run_ends_bit_for_bit(60, 0.0, 1);
}

// At 5 MPa the contacts hold the step below the Rayleigh cap (protocol/time_step.hpp): the
// checkpoint carries the step, and the resumed run updates it on the same steps.
TEST(Preparation, ResumedWhileTheStepFollowsTheModesEndsBitForBit) {
  double saved_step = 0.0;
  expect_resumed_run_ends_bit_for_bit(120, 0.3, 2, 5e6, &saved_step);
  const Specimen s = generated_specimen(120, 1.5, 8);
  EXPECT_LT(saved_step, 0.95 * preparation_step_rule(s, PreparationSettings{}).cap);
}

// A periodic cell's state (its edges, their rate, and the stress and stiffness its servo reads
// between full measurements) travels in the checkpoint too.
TEST(Preparation, APeriodicSpecimenResumedFromACheckpointEndsBitForBit) {
  expect_resumed_run_ends_bit_for_bit(120, 0.3, 2, 200e3, nullptr, true);
}

TEST(Preparation, SameSeedAndThreadsGiveTheSameRunBitForBit) {
  std::vector<Vec3> final_positions[2];
  for (auto& out : final_positions) {
    Specimen s = generated_specimen(150, 1.25, 9);
    s.material.friction = 0.5;
    Simulation sim(s, 0.1e-3, 2e-7);
    sim.drives = servo_all(100e3);
    sim.run(3000);
    out = s.clumps.position;
  }
  EXPECT_EQ(final_positions[0], final_positions[1]);
}

// Only touching pairs carry force, so the skin, fixed or adapted, changes the speed but not
// one bit of the run (a pair missed by a too-thin list would).
TEST(Preparation, AnAdaptedSkinGivesTheSameRunBitForBit) {
  std::vector<Vec3> final_positions[2];
  int builds[2];
  double skin[2];
  for (int run = 0; run < 2; ++run) {
    Specimen s = generated_specimen(150, 1.25, 9);
    s.material.friction = 0.5;
    Simulation sim(s, 0.1e-3, 2e-7);
    if (run == 1)
      sim.neighbors().adapt_skin();
    sim.drives = servo_all(100e3);
    sim.run(6000);
    final_positions[run] = s.clumps.position;
    builds[run] = sim.neighbors().builds();
    skin[run] = sim.neighbors().skin();
  }
  EXPECT_EQ(final_positions[0], final_positions[1]);
  EXPECT_NE(builds[0], builds[1]);
  EXPECT_EQ(skin[0], 0.1e-3);
  EXPECT_LT(skin[1], 0.1e-3);
}

} // namespace
} // namespace g0lab
