#include "g0lab/study/fits.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/result_rows.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace g0lab::study {
namespace {

using nlohmann::json;

void expect_run_error(const std::function<void()>& call, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "no RunError thrown, expected one mentioning \"" << fragment << "\"";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(FitLinear, RecoversExactLine) {
  const std::vector<double> xs = {-3, 0.5, 1, 2, 7.25, 10};
  std::vector<double> ys;
  for (double x : xs)
    ys.push_back(3 * x + 2);
  const LinearFit fit = fit_linear(xs, ys);
  EXPECT_NEAR(fit.slope, 3, 1e-12);
  EXPECT_NEAR(fit.intercept, 2, 1e-12);
  EXPECT_NEAR(fit.r2, 1, 1e-12);
  EXPECT_EQ(fit.points, 6);
}

TEST(FitLinear, NoisyDataMatchesHandComputedR2) {
  // x mean 2.5, y mean 2.75: Sxx = 5, Sxy = 5.5, so slope 1.1 and intercept 0; the residuals
  // -0.1, 0.8, -1.3, 0.6 give SSres = 2.7 against SStot = 8.75: R^2 = 121/175.
  const LinearFit fit = fit_linear({1, 2, 3, 4}, {1, 3, 2, 5});
  EXPECT_NEAR(fit.slope, 1.1, 1e-12);
  EXPECT_NEAR(fit.intercept, 0, 1e-12);
  EXPECT_NEAR(fit.r2, 121.0 / 175, 1e-12);
  EXPECT_EQ(fit.points, 4);
  // s^2 = 2.7 / 2 = 1.35: se(slope)^2 = s^2 / Sxx = 0.27, se(intercept)^2 = s^2 (1/4 + 2.5^2/5).
  EXPECT_NEAR(fit.slope_se, std::sqrt(0.27), 1e-12);
  EXPECT_NEAR(fit.intercept_se, std::sqrt(1.35 * 1.5), 1e-12);
}

TEST(FitLinear, StandardErrorsNeedAThirdPoint) {
  const LinearFit two = fit_linear({1, 2}, {1, 3});
  EXPECT_TRUE(std::isnan(two.slope_se));
  EXPECT_TRUE(std::isnan(two.intercept_se));
  const LinearFit exact = fit_linear({1, 2, 3}, {1, 3, 5});
  EXPECT_NEAR(exact.slope_se, 0, 1e-12);
}

TEST(FitLinear, ConstantDataIsFittedExactly) {
  const LinearFit fit = fit_linear({1, 2, 3}, {4, 4, 4});
  EXPECT_NEAR(fit.slope, 0, 1e-12);
  EXPECT_NEAR(fit.intercept, 4, 1e-12);
  EXPECT_EQ(fit.r2, 1);
}

TEST(FitLinear, RejectsDataThatCannotBeFitted) {
  expect_run_error([] { fit_linear({1}, {2}); }, "at least 2 points");
  expect_run_error([] { fit_linear({}, {}); }, "at least 2 points");
  expect_run_error([] { fit_linear({1, 2}, {1, 2, 3}); }, "2 x values but 3 y values");
  expect_run_error([] { fit_linear({0.1, 0.1, 0.1}, {1, 2, 3}); }, "x values are equal");
  expect_run_error([] { fit_linear({1, std::nan("")}, {1, 2}); }, "not finite");
}

TEST(FitPower, RecoversExactPowerLaw) {
  const std::vector<double> xs = {0.5, 1, 2, 10, 100, 1000};
  std::vector<double> ys;
  for (double x : xs)
    ys.push_back(5 * std::pow(x, 0.33));
  const PowerFit fit = fit_power(xs, ys);
  EXPECT_NEAR(fit.coefficient, 5, 1e-12);
  EXPECT_NEAR(fit.exponent, 0.33, 1e-12);
  EXPECT_NEAR(fit.r2, 1, 1e-12);
  EXPECT_NEAR(fit.r2_linear, 1, 1e-12);
  EXPECT_EQ(fit.points, 6);
}

TEST(FitPower, NoisyDataMatchesHandComputedR2InBothSpaces) {
  // In log space these are the points of the noisy linear test: A = e^0 = 1, n = 1.1.
  const std::vector<double> log_y = {1, 3, 2, 5};
  std::vector<double> xs, ys;
  for (int k = 0; k < 4; ++k) {
    xs.push_back(std::exp(k + 1.0));
    ys.push_back(std::exp(log_y[k]));
  }
  const PowerFit fit = fit_power(xs, ys);
  EXPECT_NEAR(fit.coefficient, 1, 1e-12);
  EXPECT_NEAR(fit.exponent, 1.1, 1e-12);
  EXPECT_NEAR(fit.r2, 121.0 / 175, 1e-12);
  const double y_mean = (ys[0] + ys[1] + ys[2] + ys[3]) / 4;
  double ss_res = 0, ss_tot = 0;
  for (int k = 0; k < 4; ++k) {
    ss_res += std::pow(ys[k] - std::exp(1.1 * (k + 1)), 2);
    ss_tot += std::pow(ys[k] - y_mean, 2);
  }
  EXPECT_NEAR(fit.r2_linear, 1 - ss_res / ss_tot, 1e-12);
  EXPECT_LT(fit.r2_linear, fit.r2); // the large y dominate in linear space
  // The log-space errors of the noisy linear test; A = 1, so se(A) = se(ln A).
  EXPECT_NEAR(fit.exponent_se, std::sqrt(0.27), 1e-12);
  EXPECT_NEAR(fit.coefficient_se, std::sqrt(1.35 * 1.5), 1e-12);
}

TEST(FitPower, RejectsDataThatCannotBeFitted) {
  expect_run_error([] { fit_power({2}, {3}); }, "at least 2 points");
  expect_run_error([] { fit_power({0, 1, 2}, {1, 2, 3}); }, "positive");
  expect_run_error([] { fit_power({1, 2, 3}, {1, -2, 3}); }, "positive");
  expect_run_error([] { fit_power({500, 500}, {100, 110}); }, "x values are equal");
  expect_run_error(
      [] {
        fit_power({1, std::numeric_limits<double>::infinity()}, {1, 2});
      },
      "not finite");
}

// The fits of rows as results.json holds them.
json fits_of_json(const json& rows) {
  return study_fits(io::result_rows_from_json(rows));
}

// Synthetic rows built from known laws: G0 = A p0^n per density over the p0 sweep,
// G0/p0^(1/3) = 20 CN_particle - 30 = 8 CN_sphere - 50 and nu0 = 0.9 CN_particle^-0.7 everywhere.
json synthetic_row(const std::string& sweep, const std::string& density, double p0, double g0,
                   const std::string& measurement = "probe") {
  const double norm = g0 / std::cbrt(p0);
  const double cn_particle = (norm + 30) / 20;
  return {{"specimen", sweep + "-" + density + "-" + std::to_string(p0)},
          {"sweep", sweep},
          {"measurement", measurement},
          {"density", density},
          {"p0_kPa", p0},
          {"G0_MPa", g0},
          {"cn_particle", cn_particle},
          {"cn_sphere", (norm + 50) / 8},
          {"nu0", 0.9 * std::pow(cn_particle, -0.7)}};
}

json synthetic_rows() {
  json rows = json::array();
  for (double p : {100.0, 200.0, 500.0, 1000.0}) {
    rows.push_back(synthetic_row("p0", "dense", p, 20 * std::pow(p, 0.5)));
    rows.push_back(synthetic_row("p0", "loose", p, 12 * std::pow(p, 0.45)));
  }
  // One pressure only: no power law can be fitted for this density.
  rows.push_back(synthetic_row("p0", "intermediate", 500, 150));
  rows.push_back(synthetic_row("friction", "intermediate", 500, 180));
  // A negative Poisson's ratio stays in the G0 fits but is left out of the nu0 power fits.
  json negative_nu = synthetic_row("aspect_ratio", "dense", 500, 250);
  negative_nu["nu0"] = -0.02;
  rows.push_back(negative_nu);
  // A failed measurement (G0 null) enters no fit.
  json failed = synthetic_row("aspect_ratio", "loose", 500, 100);
  failed["G0_MPa"] = nullptr;
  failed["nu0"] = nullptr;
  rows.push_back(failed);
  return rows;
}

TEST(StudyFits, RecoversTheLawsOfSyntheticRows) {
  const json fits = fits_of_json(synthetic_rows());
  EXPECT_EQ(fits["measurement"], "probe");
  EXPECT_FALSE(fits.contains("by_measurement"));

  const json& dense = fits["G0_vs_p0"]["dense"];
  EXPECT_NEAR(dense["coefficient"].get<double>(), 20, 1e-10);
  EXPECT_NEAR(dense["exponent"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(dense["r2"].get<double>(), 1, 1e-12);
  EXPECT_EQ(dense["points"], 4);
  EXPECT_EQ(dense["equation"], "G0 = 20 p0^0.5");
  const json& loose = fits["G0_vs_p0"]["loose"];
  EXPECT_NEAR(loose["coefficient"].get<double>(), 12, 1e-10);
  EXPECT_NEAR(loose["exponent"].get<double>(), 0.45, 1e-12);
  EXPECT_EQ(loose["equation"], "G0 = 12 p0^0.45");
  EXPECT_NE(fits["G0_vs_p0"]["intermediate"]["error"].get<std::string>().find(
                "G0_vs_p0 intermediate: power fit: needs at least 2 points, got 1"),
            std::string::npos)
      << fits["G0_vs_p0"]["intermediate"];

  const json& particle = fits["G0norm_vs_cn_particle"];
  EXPECT_NEAR(particle["slope"].get<double>(), 20, 1e-10);
  EXPECT_NEAR(particle["intercept"].get<double>(), -30, 1e-9);
  EXPECT_NEAR(particle["r2"].get<double>(), 1, 1e-12);
  EXPECT_EQ(particle["points"], 11);
  EXPECT_EQ(particle["equation"], "G0/p0^(1/3) = 20 CN_particle - 30");
  const json& sphere = fits["G0norm_vs_cn_sphere"];
  EXPECT_NEAR(sphere["slope"].get<double>(), 8, 1e-10);
  EXPECT_NEAR(sphere["intercept"].get<double>(), -50, 1e-9);
  EXPECT_EQ(sphere["points"], 11);

  const json& nu_cn = fits["nu0_vs_cn_particle"];
  EXPECT_NEAR(nu_cn["coefficient"].get<double>(), 0.9, 1e-12);
  EXPECT_NEAR(nu_cn["exponent"].get<double>(), -0.7, 1e-12);
  EXPECT_EQ(nu_cn["points"], 10);
  EXPECT_EQ(nu_cn["skipped"], 1);
  EXPECT_EQ(nu_cn["equation"], "nu0 = 0.9 CN_particle^-0.7");
  const json& nu_norm = fits["nu0_vs_G0norm"];
  EXPECT_EQ(nu_norm["points"], 10);
  EXPECT_EQ(nu_norm["skipped"], 1);
  EXPECT_GT(nu_norm["r2"].get<double>(), 0.9);
  EXPECT_EQ(nu_norm["equation"].get<std::string>().rfind("nu0 = ", 0), 0);
}

// A specimen that several series share (the base specimen of the shape, density and deposition
// sweeps) has a row in each, but is one point of the fits across the study.
TEST(StudyFits, CountsASpecimenSharedBySeriesOnce) {
  json rows = synthetic_rows();
  for (const std::string series : {"density", "deposition"}) {
    json shared = rows[2]; // the dense 200 kPa specimen of the p0 sweep
    shared["sweep"] = series;
    rows.push_back(shared);
  }
  json off_law = synthetic_row("aspect_ratio", "medium", 500, 300);
  off_law["G0_MPa"] = 400.0; // off the CN law: it would move the slope if counted twice
  rows.push_back(off_law);
  const json once = fits_of_json(rows);
  rows.push_back(off_law);
  const json twice = fits_of_json(rows);
  EXPECT_EQ(once["G0norm_vs_cn_particle"]["points"], 12);
  EXPECT_EQ(once["G0norm_vs_cn_particle"], twice["G0norm_vs_cn_particle"]);
  EXPECT_EQ(once["nu0_vs_G0norm"], twice["nu0_vs_G0norm"]);
  EXPECT_EQ(once["G0_vs_p0"]["dense"]["points"], 4);
}

TEST(StudyFits, FitsEachMeasurementSeparately) {
  json rows = synthetic_rows();
  for (double p : {100.0, 200.0, 500.0, 1000.0})
    rows.push_back(synthetic_row("p0", "dense", p, 21 * std::pow(p, 0.5), "linear"));
  const json fits = fits_of_json(rows);
  EXPECT_EQ(fits["measurement"], "probe");
  EXPECT_NEAR(fits["G0_vs_p0"]["dense"]["coefficient"].get<double>(), 20, 1e-10);
  EXPECT_EQ(fits["G0norm_vs_cn_particle"]["points"], 11);
  const json& linear = fits["by_measurement"]["linear"];
  EXPECT_NEAR(linear["G0_vs_p0"]["dense"]["coefficient"].get<double>(), 21, 1e-10);
  EXPECT_FALSE(linear["G0_vs_p0"].contains("loose"));
  EXPECT_EQ(linear["G0norm_vs_cn_particle"]["points"], 4);
  // The probe fits appear both at the top level and among the measurements.
  json probe = fits;
  probe.erase("by_measurement");
  probe.erase("measurement");
  EXPECT_EQ(fits["by_measurement"]["probe"], probe);
}

TEST(StudyFits, ReportsFitsThatCannotBeMade) {
  const json fits = fits_of_json(json::array());
  EXPECT_EQ(fits["measurement"], "probe");
  EXPECT_EQ(fits["G0_vs_p0"]["error"], "G0_vs_p0: no rows with sweep \"p0\"");
  for (const char* name :
       {"G0norm_vs_cn_particle", "G0norm_vs_cn_sphere", "nu0_vs_cn_particle", "nu0_vs_G0norm"})
    EXPECT_TRUE(fits[name].contains("error")) << name << ": " << fits[name];

  // Two specimens at one pressure: every quantity is available but no x varies.
  json same =
      json::array({synthetic_row("p0", "dense", 500, 200), synthetic_row("p0", "dense", 500, 200)});
  same[1]["specimen"] = "p0-dense-500-seed-2";
  const json fits_same = fits_of_json(same);
  EXPECT_NE(fits_same["G0_vs_p0"]["dense"]["error"].get<std::string>().find("x values are equal"),
            std::string::npos);
  EXPECT_NE(fits_same["G0norm_vs_cn_sphere"]["error"].get<std::string>().find(
                "G0norm_vs_cn_sphere: linear fit"),
            std::string::npos);

  json all_negative = same;
  for (json& row : all_negative)
    row["nu0"] = -0.1;
  const json nu = fits_of_json(all_negative)["nu0_vs_cn_particle"];
  EXPECT_TRUE(nu.contains("error"));
  EXPECT_EQ(nu["skipped"], 2);
}

TEST(StudyFits, RejectsRowsThatAreNotAnArrayOfObjects) {
  expect_run_error([] { fits_of_json(json::object()); }, "array");
  expect_run_error([] { fits_of_json(json::array({1, 2})); }, "object");
}

} // namespace
} // namespace g0lab::study
