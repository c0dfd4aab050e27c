// The result files a study reads back: what io/ writes from a report is what it reads from the
// file, key for key, so a key renamed on one side only fails here. The values are distinct and
// not round, so a field read from the wrong key shows.
#include "g0lab/io/measurement_files.hpp"
#include "g0lab/io/preparation_file.hpp"
#include "g0lab/io/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace g0lab::io {
namespace {

namespace fs = std::filesystem;

// Per process: ctest runs each test in a process of its own, two at a time.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("g0lab_files_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

StateMeasures some_state(double shift) {
  StateMeasures m;
  m.wall_stress = {500.1e3 + shift, 499.7e3, 500.3e3};
  m.mean_stress = 500.03e3;
  m.void_ratio = 0.6123 + shift;
  m.solid_fraction = 1.0 / 1.6123;
  m.cn_particle = {5.12 + shift, 5.43, 1234, 7, 3};
  m.cn_sphere = {6.21 + shift, 6.55, 2345, 5, 2};
  m.contact_normal_fabric = Mat3::Identity() / 3.0;
  m.contact_normal_fabric(0, 0) += 0.011;
  m.contact_normal_fabric(2, 2) -= 0.011;
  m.orientation_fabric = Mat3::Identity() / 3.0;
  m.orientation_fabric(1, 1) += 0.023;
  m.orientation_fabric(2, 2) -= 0.023;
  return m;
}

MobilisedFriction some_friction(double shift) {
  MobilisedFriction f;
  f.contacts = 987;
  f.mean = 0.4321 + shift;
  for (int k = 0; k < MobilisedFriction::bins; ++k)
    f.histogram[k] = 3 * k + 1;
  f.fraction_near_limit = {0.031 + shift, 0.087, 0.173};
  f.stiffness_fraction_near_limit = {0.029, 0.081 + shift, 0.166};
  return f;
}

void expect_same(const MobilisedFriction& a, const MobilisedFriction& b) {
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.histogram, b.histogram);
  EXPECT_EQ(a.fraction_near_limit, b.fraction_near_limit);
  EXPECT_EQ(a.stiffness_fraction_near_limit, b.stiffness_fraction_near_limit);
}

TEST(ResultFiles, ProbeJsonReadsBackWhatTheReportSays) {
  ProbeReport p;
  p.settings.strain_rate = 2.5e-4;
  p.settings.gamma_levels = {3e-7, 1e-6};
  p.settings.conditioning.unload_fraction = 0.02;
  p.settings.conditioning.steps = 12345;
  p.result.curve.resize(2);
  p.result.curve[1].gamma = 1.01e-6;
  p.result.levels = {{3.02e-7, 150.5e6, 0.21, 151.5e6, 0.22},
                     {1.01e-6, 148.25e6, 0.2041, 148.9e6, 0.205}};
  p.result.max_sliding_fraction = 0.0162;
  p.result.holds = 7;
  p.result.wall_time = 4.625;
  p.prepared.state = some_state(0.0);
  p.start.emplace();
  p.start->state = some_state(0.001);
  p.start->friction = some_friction(0.002);
  p.linearity_deviation = 0.0044;
  p.small_strain = true;
  p.rate_check = RateCheck{{1.01e-6, 147.89e6, 0.204, 148.0e6, 0.2}, 0.00085, true};
  const fs::path file = scratch("probe.json");
  write_json(to_json(p), file);

  const StoredProbe s = read_probe_file(file);
  EXPECT_EQ(s.strain_rate, 2.5e-4);
  EXPECT_TRUE(s.gamma_levels_recorded);
  EXPECT_EQ(s.gamma_levels, p.settings.gamma_levels);
  EXPECT_TRUE(s.conditioned);
  EXPECT_EQ(s.conditioning.unload_fraction, 0.02);
  EXPECT_EQ(s.conditioning.rest_friction, 0.0);
  EXPECT_EQ(s.conditioning.steps, 12345);
  ASSERT_TRUE(s.rate_change);
  EXPECT_EQ(*s.rate_change, 0.00085);
  EXPECT_EQ(s.g0_mpa, 148.25);
  EXPECT_EQ(s.nu0, 0.2041);
  EXPECT_EQ(s.g0_secant_mpa, 148.9);
  EXPECT_EQ(s.sliding_fraction, 0.0162);
  EXPECT_TRUE(s.small_strain);
  EXPECT_EQ(s.drift_holds, 7);
  EXPECT_EQ(s.wall_time_s, 4.625);
  EXPECT_EQ(s.e0_start, p.start->state.void_ratio);
  EXPECT_EQ(s.cn_particle_start, p.start->state.cn_particle.raw);
  EXPECT_EQ(s.cn_sphere_start, p.start->state.cn_sphere.raw);
  EXPECT_NE(s.e0_start, p.prepared.state.void_ratio); // the held state's, not the prepared one
  ASSERT_TRUE(s.friction_start);
  expect_same(*s.friction_start, *p.start->friction);

  // A G0 that came out NaN (written as null) reads back as NaN, not as an error.
  nlohmann::json j = read_json(file);
  j["G0_MPa"] = nullptr;
  write_json(j, file);
  EXPECT_TRUE(std::isnan(read_probe_file(file).g0_mpa));
  fs::remove_all(file.parent_path());
}

TEST(ResultFiles, AnalysisAndSummaryJsonReadBackWhatTheReportsSay) {
  AnalysisReport a;
  a.prepared.state = some_state(0.0);
  a.prepared.orientation.angle_to_x = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  a.prepared.orientation.xz_projection = std::vector<int>(18, 2);
  a.prepared.friction = some_friction(0.0);
  const fs::path file = scratch("analysis.json");
  write_json(to_json(a), file);
  const StoredAnalysis sa = read_analysis_file(file);
  EXPECT_EQ(sa.orientation_histogram, to_json(a.prepared.orientation));
  EXPECT_EQ(sa.orientation_histogram["bin_edges_deg"].size(), 10u);
  ASSERT_TRUE(sa.friction);
  expect_same(*sa.friction, *a.prepared.friction);

  PreparationReport r;
  r.state = some_state(0.0);
  r.confining_pressure = 250e3;
  r.method = PreparationMethod::fire;
  r.result.steps = 54321;
  r.result.time_step = 1.25e-7;
  r.result.stages = {{"compress", 54321, 12.5, 8.5e-6, true}};
  r.wall_time_s = 13.75;
  r.continued_from = "ar1.5-random-mu0-p100-n300-s1-0123abcd";
  const fs::path summary = scratch("summary.json");
  write_json(to_json(r), summary);
  const StoredPreparation sp = read_preparation_file(summary);
  EXPECT_EQ(sp.e0, r.state.void_ratio);
  EXPECT_EQ(sp.cn_particle, r.state.cn_particle.raw);
  EXPECT_EQ(sp.cn_sphere, r.state.cn_sphere.raw);
  EXPECT_EQ(sp.cn_particle_mech, r.state.cn_particle.mechanical);
  EXPECT_EQ(sp.cn_sphere_mech, r.state.cn_sphere.mechanical);
  EXPECT_EQ(sp.orientation_anisotropy, deviatoric_intensity(r.state.orientation_fabric));
  EXPECT_EQ(sp.contact_normal_anisotropy, deviatoric_intensity(r.state.contact_normal_fabric));
  EXPECT_GT(sp.orientation_anisotropy, sp.contact_normal_anisotropy); // distinct, not swapped
  EXPECT_EQ(sp.steps, 54321);
  EXPECT_EQ(sp.method, "fire");
  EXPECT_EQ(sp.wall_time_s, 13.75);
  EXPECT_EQ(sp.continued_from, r.continued_from);
  EXPECT_EQ(sp.confining_pressure, 250e3);
  EXPECT_EQ(sp.time_step, 1.25e-7);
  const StageResult stage = stage_result_from_json(read_json(summary)["stages"][0]);
  EXPECT_EQ(stage.name, "compress");
  EXPECT_EQ(stage.steps, 54321);
  EXPECT_TRUE(stage.fire);
  fs::remove_all(file.parent_path());
}

} // namespace
} // namespace g0lab::io
