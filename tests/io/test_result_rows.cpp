// The study's result rows: what a row writes is what it reads back, column for column, which
// columns are absent and which are null, results.csv's columns, and rows of older versions.
#include "g0lab/io/result_rows.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace g0lab::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A probe row with every group of columns; its values are distinct, so a field read from the
// wrong column shows.
ResultRow probe_row() {
  ResultRow r;
  r.series = "pressure, dense";
  r.sweep = "p0";
  r.density = "dense";
  r.specimen = "s1";
  r.aspect_ratio = 1.5;
  r.friction_prep = 0.25;
  r.p0_kPa = 500.0;
  r.deposition_angle_deg = 45.0;
  r.particles = 300;
  r.seed = 3;
  r.prepared = PreparedColumns{0.61, 5.2, 7.9, 4.8, 7.1, 0.13, 0.021, 123456, "fire", 41.5, "p100"};
  r.orientation_histogram = json{{"angle_to_x", {1, 2}}};
  MobilisedFriction m;
  m.mean = 0.31;
  m.histogram[19] = 7;
  m.fraction_near_limit = {0.01, 0.02, 0.05};
  m.stiffness_fraction_near_limit = {0.003, 0.006, 0.04};
  r.friction = FrictionColumns{"probe_start", m};
  r.held = HeldColumns{2.5e-6, StartColumns{0.6, 5.25, 7.95}};
  r.g0_mpa = 151.25;
  r.nu0 = 0.21;
  r.not_elastic = "negative nu0 (-0.1)";
  r.measure_wall_time_s = 12.5;
  r.probe = ProbeColumns{0.012, 150.5, true, 4, 3.5, 0.004};
  return r;
}

// The linear solve's row of a specimen without a probe, with the prestressed answer.
ResultRow linear_row() {
  ResultRow r;
  r.measurement = "linear";
  r.specimen = "s2";
  r.g0_mpa = 160.0;
  r.nu0 = 0.19;
  r.measure_wall_time_s = 1.25;
  r.solve = SolveColumns{"specimen", false, linear::Moduli{158.5, 0.195}, {}};
  return r;
}

// A periodic specimen's linear row, with its cell tensor's columns.
ResultRow periodic_row() {
  ResultRow r = linear_row();
  r.solve->prestress.reset();
  r.solve->tensor = TensorColumns{{1400.5, 1410.25, 1390.0},
                                  {670.5, 675.0, 676.25},
                                  {1300.0, 1310.0, 1290.0},
                                  {600.0, 610.0, 620.0},
                                  0.997,
                                  1.125};
  return r;
}

ResultRow read_back(const json& j) {
  return result_rows_from_json(json::array({j})).at(0);
}

TEST(ResultRows, WhatARowWritesItReadsBack) {
  for (const ResultRow& row : {probe_row(), linear_row(), periodic_row(), ResultRow{}}) {
    const json j = to_json(row);
    EXPECT_EQ(to_json(read_back(j)).dump(), j.dump());
  }
  const ResultRow back = read_back(to_json(probe_row()));
  ASSERT_TRUE(back.prepared && back.friction && back.held && back.held->start && back.probe);
  EXPECT_EQ(back.prepared->steps, 123456);
  EXPECT_EQ(back.prepared->continued_from, "p100");
  EXPECT_EQ(back.friction->friction.histogram[19], 7);
  EXPECT_EQ(back.held->start->cn_particle, 5.25);
  EXPECT_EQ(back.probe->drift_holds, 4);
  EXPECT_FALSE(back.solve);
  const ResultRow linear = read_back(to_json(linear_row()));
  ASSERT_TRUE(linear.solve && linear.solve->prestress);
  EXPECT_EQ(linear.solve->prestress->g0, 158.5);
  EXPECT_FALSE(linear.solve->slip_converged);
  EXPECT_FALSE(linear.probe || linear.held || linear.prepared);
  EXPECT_FALSE(linear.solve->tensor);
  const ResultRow periodic = read_back(to_json(periodic_row()));
  ASSERT_TRUE(periodic.solve && periodic.solve->tensor);
  EXPECT_EQ(number(periodic, "G_xz_MPa"), 675.0);
  EXPECT_EQ(number(periodic, "E_z_coulomb_MPa"), 1290.0);
  EXPECT_EQ(number(periodic, "zener_ratio"), 0.997);
  EXPECT_TRUE(std::isnan(number(linear, "G_xz_MPa")));
}

// A measurement not made has G0, nu0 and not_elastic null; the probe's columns are there exactly
// when its file was: crept_per_s (null unless it crept) on every row of the specimen, the creep's
// uncertainty (null unless it crept) on the probe's row.
TEST(ResultRows, ColumnsAreNullOrAbsentAsTheFilesWere) {
  const json none = to_json(ResultRow{});
  for (const char* column : {"G0_MPa", "nu0", "not_elastic", "deposition_angle_deg"}) {
    ASSERT_TRUE(none.contains(column)) << column;
    EXPECT_TRUE(none[column].is_null()) << column;
  }
  for (const char* column : {"crept_per_s", "G0_creep_uncertainty_MPa", "e0", "error", "state",
                             "limit_state", "measure_wall_time_s", "continued_from"})
    EXPECT_FALSE(none.contains(column)) << column;
  EXPECT_EQ(none["orientation"], "random");

  ResultRow held = linear_row();
  held.held = HeldColumns{};
  ResultRow probe = probe_row();
  probe.held->crept_per_s.reset();
  probe.probe->g0_creep_uncertainty_mpa.reset();
  probe.probe->rate_change.reset();
  const json j = to_json(held), k = to_json(probe);
  EXPECT_TRUE(j.at("crept_per_s").is_null());
  EXPECT_FALSE(j.contains("e0_start"));
  EXPECT_TRUE(k.at("crept_per_s").is_null());
  EXPECT_TRUE(k.at("G0_creep_uncertainty_MPa").is_null());
  EXPECT_FALSE(k.contains("rate_change"));
  EXPECT_EQ(k["orientation"], "deposition");
  EXPECT_EQ(k["near_limit_kt_1pct"], 0.006);
}

// A row of an older results.json (no not_elastic, no probe start, some near-limit columns of
// later versions missing), and one written by hand with a few columns.
TEST(ResultRows, OlderRowsReadWithTheirColumnsMissing) {
  const ResultRow old = read_back({{"series", "s"},
                                   {"measurement", "linear"},
                                   {"G0_MPa", 120.5},
                                   {"nu0", 0.2},
                                   {"e0", 0.7},
                                   {"cn_particle", 4.5},
                                   {"limit_state", "specimen"},
                                   {"near_limit_1pct", 0.03},
                                   {"near_limit_kt_1pct", 0.02},
                                   {"state", "specimen"},
                                   {"slip_converged", true}});
  EXPECT_FALSE(old.not_elastic);
  EXPECT_FALSE(old.held);
  ASSERT_TRUE(old.prepared && old.friction && old.solve);
  EXPECT_TRUE(std::isnan(old.prepared->cn_sphere));
  EXPECT_EQ(number(old, "near_limit_1pct"), 0.03);
  EXPECT_TRUE(std::isnan(number(old, "near_limit_kt_0.1pct")));
  EXPECT_EQ(number(old, "G0_MPa"), 120.5);
  EXPECT_EQ(number(old, "e0"), 0.7);

  const ResultRow bare = read_back({{"cn_sphere", 6.5}, {"G0_MPa", nullptr}});
  EXPECT_EQ(bare.measurement, "probe"); // the protocol's measurement
  ASSERT_TRUE(bare.prepared);
  EXPECT_EQ(number(bare, "cn_sphere"), 6.5);
  for (const char* column : {"G0_MPa", "nu0", "e0", "p0_kPa", "sliding_fraction", "near_limit_1pct",
                             "deposition_angle_deg"})
    EXPECT_TRUE(std::isnan(number(bare, column))) << column;
  EXPECT_THROW(number(bare, "G0"), std::logic_error);
}

TEST(ResultRows, CsvHasTheTableColumnsEmptyWhereNull) {
  const fs::path file =
      fs::temp_directory_path() / ("g0lab_rows_" + std::to_string(getpid()) + ".csv");
  write_results_csv({probe_row(), linear_row()}, file);
  std::ifstream in(file);
  std::string header, probe, linear, end;
  std::getline(in, header);
  std::getline(in, probe);
  std::getline(in, linear);
  EXPECT_FALSE(std::getline(in, end));
  fs::remove(file);
  EXPECT_EQ(
      header,
      "series,sweep,density,measurement,specimen,aspect_ratio,orientation,"
      "deposition_angle_deg,friction_prep,preparation_method,p0_kPa,particles,boundary,seed,e0,"
      "cn_particle,cn_sphere,cn_particle_mech,cn_sphere_mech,orientation_anisotropy,e0_start,"
      "cn_particle_start,cn_sphere_start,G0_MPa,nu0,G0_prestress_MPa,nu0_prestress,"
      "small_strain,crept_per_s,G0_creep_uncertainty_MPa,not_elastic,sliding_fraction,"
      "limit_state,mobilised_friction_mean,near_limit_0.1pct,near_limit_1pct,near_limit_5pct,"
      "near_limit_kt_0.1pct,near_limit_kt_1pct,near_limit_kt_5pct,prepare_wall_time_s,"
      "measure_wall_time_s,error");
  EXPECT_EQ(probe,
            R"x("pressure, dense","p0","dense","probe","s1",1.5,"deposition",45.0,0.25,)x"
            R"x("fire",500.0,300,"walls",3,0.61,5.2,7.9,4.8,7.1,0.13,0.6,5.25,7.95,151.25,0.21,,,)x"
            R"x(true,2.5e-06,3.5,"negative nu0 (-0.1)",0.012,"probe_start",0.31,0.01,0.02,)x"
            R"x(0.05,0.003,0.006,0.04,41.5,12.5,)x");
  EXPECT_EQ(linear,
            R"x("","","","linear","s2",0.0,"random",,0.0,,0.0,0,"walls",0,,,,,,,,,,160.0,0.19,)x"
            R"x(158.5,0.195,,,,,,,,,,,,,,,1.25,)x");
}

// A periodic specimen's tensor adds its columns after the prestressed answer's, on every row
// (empty where a row has none); a walled study's table has none of them (above).
TEST(ResultRows, CsvHasTheTensorColumnsWhereARowHasATensor) {
  const fs::path file =
      fs::temp_directory_path() / ("g0lab_rows_tensor_" + std::to_string(getpid()) + ".csv");
  write_results_csv({probe_row(), periodic_row()}, file);
  std::ifstream in(file);
  std::string header, probe, periodic;
  std::getline(in, header);
  std::getline(in, probe);
  std::getline(in, periodic);
  fs::remove(file);
  EXPECT_NE(header.find("G0_prestress_MPa,nu0_prestress,E_x_MPa,E_y_MPa,E_z_MPa,G_yz_MPa,G_xz_MPa,"
                        "G_xy_MPa,zener_ratio,E_x_coulomb_MPa,E_y_coulomb_MPa,E_z_coulomb_MPa,"
                        "G_yz_coulomb_MPa,G_xz_coulomb_MPa,G_xy_coulomb_MPa,affine_shear_ratio,"
                        "small_strain"),
            std::string::npos)
      << header;
  EXPECT_NE(periodic.find(",160.0,0.19,,,1400.5,1410.25,1390.0,670.5,675.0,676.25,0.997,1300.0,"
                          "1310.0,1290.0,600.0,610.0,620.0,1.125,"),
            std::string::npos)
      << periodic;
  EXPECT_NE(probe.find(",,,,,,,,,,,,,,"), std::string::npos) << probe;
}

} // namespace
} // namespace g0lab::io
