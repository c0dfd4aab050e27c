// Aggregates over seeds and the reference study's claims, on synthetic result rows whose means
// and scatter are known: seed s of a condition carries a deviation of (s - 2) times an amplitude
// (seeds 1, 2, 3), so the mean is the condition's value exactly and the standard deviation is the
// amplitude.
#include "g0lab/io/result_rows.hpp"
#include "g0lab/study/claims.hpp"
#include "g0lab/study/summary.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

namespace g0lab::study {
namespace {

using nlohmann::json;

struct Point {
  double cn_particle, e0;
};

// The laws of the synthetic study: G0/p0^(1/3) = 5 CN-particle (times 1 + g0_noise (s - 2)),
// nu0 = 0.8 / CN-particle, CN-sphere = CN-particle + 3 (AR - 1). So G0 = A p0^(1/3) in a pressure
// series, G0/p0^(1/3) is exactly linear in CN-particle and nu0 is a power law of exponent -1 in
// both CN-particle and G0/p0^(1/3).
struct Synthetic {
  std::vector<int> seeds = {1, 2, 3};
  double g0_noise = 0.01;
  // CN-particle of the shape series by AR, per density.
  std::map<double, double> dense_shape = {
      {1.0, 5.0}, {1.5, 6.0}, {1.75, 6.05}, {2.0, 6.05}, {2.5, 6.1}};
  std::map<double, double> loose_shape = {
      {1.0, 3.5}, {1.5, 4.0}, {1.75, 4.25}, {2.0, 4.5}, {2.5, 5.0}};
  double dense_angle_factor = 0.0; // relative rise of G0 from 0 to 90 degrees, dense
  bool deposition = true;
  std::function<double(int)> loose_shape_noise = [](int) { return 0.0; };

  json rows() const {
    json out = json::array();
    int id = 0;
    const auto add = [&](const std::string& series, const std::string& sweep,
                         const std::string& density, double ar, double p0, json angle,
                         double friction, Point pt, double g0_factor, int seed) {
      const double s = seed - 2;
      const double g0 = 5 * pt.cn_particle * std::cbrt(p0) * (1 + g0_noise * s) * g0_factor;
      out.push_back({{"series", series},
                     {"sweep", sweep},
                     {"density", density},
                     {"measurement", "probe"},
                     {"specimen", fmt::format("s{}", id++)},
                     {"aspect_ratio", ar},
                     {"deposition_angle_deg", angle},
                     {"friction_prep", friction},
                     {"p0_kPa", p0},
                     {"particles", 100},
                     {"seed", seed},
                     {"e0", pt.e0},
                     {"cn_particle", pt.cn_particle},
                     {"cn_sphere", pt.cn_particle + 3 * (ar - 1)},
                     {"cn_particle_mech", pt.cn_particle},
                     {"cn_sphere_mech", pt.cn_particle},
                     {"G0_MPa", g0},
                     {"nu0", 0.8 / pt.cn_particle}});
    };
    for (int seed : seeds) {
      for (double p : {100.0, 500.0, 2000.0}) {
        add("pressure", "p0", "dense", 1.5, p, nullptr, 0.0, {6.0, 0.55}, 1, seed);
        add("pressure", "p0", "loose", 1.5, p, nullptr, 0.5, {4.5, 0.8}, 1, seed);
      }
      for (double f : {0.0, 0.25, 0.5})
        add("density", "friction", f == 0 ? "dense" : (f == 0.5 ? "loose" : "intermediate"), 1.5,
            500, nullptr, f, {6 - 3 * f, 0.55 + 0.5 * f}, 1, seed);
      if (deposition)
        for (const std::string density : {"dense", "loose"})
          for (double angle : {0.0, 45.0, 90.0, -1.0}) {
            const bool dense = density == "dense";
            const double factor = dense && angle >= 0 ? 1 + dense_angle_factor * angle / 90 : 1;
            add("deposition", "deposition_angle", density, 1.5, 500,
                angle < 0 ? json(nullptr) : json(angle), dense ? 0.0 : 0.5,
                {dense ? 6.0 : 4.5, dense ? 0.55 : 0.8}, factor, seed);
          }
      for (const auto& [ar, cn] : dense_shape)
        add("shape", "aspect_ratio", "dense", ar, 500, nullptr, 0.0, {cn, 0.55}, 1, seed);
      for (const auto& [ar, cn] : loose_shape)
        add("shape", "aspect_ratio", "loose", ar, 500, nullptr, 0.5, {cn, 0.8},
            1 + loose_shape_noise(seed), seed);
    }
    return out;
  }
};

std::map<std::string, Claim> by_id(const json& json_rows) {
  const std::vector<io::ResultRow> rows = io::result_rows_from_json(json_rows);
  std::map<std::string, Claim> out;
  for (auto& c : check_claims(rows, summarise(rows)))
    out[c.id] = c;
  return out;
}

TEST(Summary, MeanStandardDeviationAndStandardErrorOverSeeds) {
  const json rows = Synthetic{}.rows();
  const auto conditions = summarise(io::result_rows_from_json(rows));
  const Condition* c = find_condition(conditions, "pressure", "dense", "probe", 500.0);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->realizations, 3);
  EXPECT_EQ(c->label, "500");
  const Statistic& g = c->statistics.at("G0_MPa");
  const double mean = 5 * 6.0 * std::cbrt(500.0);
  EXPECT_EQ(g.n, 3);
  EXPECT_NEAR(g.mean, mean, 1e-9 * mean);
  EXPECT_NEAR(g.std, 0.01 * mean, 1e-9 * mean); // deviations -a, 0, +a: sample std a
  EXPECT_NEAR(g.sem, 0.01 * mean / std::sqrt(3.0), 1e-9 * mean);
  EXPECT_EQ(c->statistics.at("e0").std, 0.0);
  const Condition* random = find_condition(conditions, "deposition", "loose", "probe", {});
  ASSERT_NE(random, nullptr);
  EXPECT_EQ(random->label, "random");
  // 3 pressures x 2 densities + 3 frictions + 2 x 4 angles + 2 x 5 AR.
  EXPECT_EQ(conditions.size(), 6u + 3 + 8 + 10);
}

TEST(Summary, OneRealizationHasNoScatterAndFailuresAreCounted) {
  json rows = Synthetic{{1}}.rows();
  rows[0]["error"] = "probe failed";
  rows[0]["G0_MPa"] = nullptr;
  const auto conditions = summarise(io::result_rows_from_json(rows));
  const Condition& c = conditions.front();
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.statistics.at("G0_MPa").n, 0);
  EXPECT_TRUE(std::isnan(c.statistics.at("G0_MPa").mean));
  EXPECT_EQ(c.statistics.at("e0").n, 1);
  EXPECT_TRUE(std::isnan(c.statistics.at("e0").std));
  const json j = summary_json(conditions);
  EXPECT_TRUE(j[0]["statistics"]["e0"]["std"].is_null());
  const std::string csv = summary_csv(conditions);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).find("series,sweep,density,measurement,value"), 0u);
  // The first condition: 1 realization, 1 failed, G0 with n 0 and empty mean, std, sem.
  EXPECT_NE(csv.find(R"("pressure","p0","dense","probe","100",1,1,)"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0,,,"), std::string::npos);
}

// The cell tensor's columns are summarised where a row has them (a periodic specimen's linear
// rows), and the summary of a walled study has none of them.
TEST(Summary, TheCellTensorIsSummarisedWhereRowsHaveIt) {
  const std::vector<io::ResultRow> walled = io::result_rows_from_json(Synthetic{{1}}.rows());
  EXPECT_FALSE(summarise(walled).front().statistics.contains("G_xz_MPa"));
  EXPECT_EQ(summary_csv(summarise(walled)).find("G_xz_MPa"), std::string::npos);
  std::vector<io::ResultRow> rows;
  for (const double g : {670.0, 680.0}) {
    io::ResultRow r;
    r.series = "size";
    r.sweep = "particles";
    r.measurement = "linear";
    r.particles = 500;
    r.g0_mpa = 600.0;
    r.solve = io::SolveColumns{};
    r.solve->tensor = io::TensorColumns{};
    r.solve->tensor->shear = {g, g, g};
    rows.push_back(r);
  }
  const std::vector<Condition> conditions = summarise(rows);
  const Condition& c = conditions.front();
  EXPECT_EQ(c.statistics.at("G_xz_MPa").n, 2);
  EXPECT_DOUBLE_EQ(c.statistics.at("G_xz_MPa").mean, 675.0);
  EXPECT_NE(summary_csv(summarise(rows)).find(",G_xz_MPa_n,G_xz_MPa_mean,"), std::string::npos);
}

TEST(Verdicts, IntervalRulesAtTwoStandardErrors) {
  EXPECT_EQ(exceeds({1.0, 0.4}, 0), Verdict::supported);
  EXPECT_EQ(exceeds({1.0, 0.6}, 0), Verdict::inconclusive);
  EXPECT_EQ(exceeds({-1.0, 0.4}, 0), Verdict::contradicted);
  EXPECT_EQ(exceeds({1.0, std::nan("")}, 0), Verdict::inconclusive);
  EXPECT_EQ(falls_below({1.0, 0.04}, 1.1), Verdict::supported);
  EXPECT_EQ(falls_below({1.2, 0.04}, 1.1), Verdict::contradicted);
  EXPECT_EQ(lies_within({-1.0, 0.1}, -1.25, -0.75), Verdict::supported);
  EXPECT_EQ(lies_within({-1.2, 0.1}, -1.25, -0.75), Verdict::inconclusive);
  EXPECT_EQ(lies_within({-2.0, 0.1}, -1.25, -0.75), Verdict::contradicted);
  EXPECT_EQ(all_of({Verdict::supported, Verdict::inconclusive}), Verdict::inconclusive);
  EXPECT_EQ(all_of({Verdict::supported, Verdict::contradicted}), Verdict::contradicted);
  EXPECT_EQ(all_of({Verdict::supported, Verdict::supported}), Verdict::supported);
  EXPECT_EQ(all_of({}), Verdict::inconclusive);
}

TEST(Claims, AStudyThatFollowsTheReferenceLawsSupportsEveryClaim) {
  const auto claims = by_id(Synthetic{}.rows());
  ASSERT_EQ(claims.size(), 11u);
  for (const auto& [id, c] : claims)
    EXPECT_EQ(c.verdict, Verdict::supported) << id << ": " << c.value << " -- " << c.reason;
  // The numbers behind them are the synthetic laws.
  EXPECT_NEAR(claims.at("1").numbers["dense"]["n"]["value"].get<double>(), 1.0 / 3, 1e-3);
  EXPECT_NEAR(claims.at("7a").numbers["exponent"]["value"].get<double>(), -1, 1e-12);
  EXPECT_NEAR(claims.at("7b").numbers["exponent"]["value"].get<double>(), -1, 0.05);
  EXPECT_NEAR(claims.at("4a").numbers["d1"]["value"].get<double>(), 5 * 1.0 * std::cbrt(500.0),
              1e-9);
}

TEST(Claims, OneRealizationLeavesTheMeanComparisonsInconclusive) {
  const auto claims = by_id(Synthetic{{2}}.rows());
  for (const char* id : {"3", "4a", "4b", "5a"})
    EXPECT_EQ(claims.at(id).verdict, Verdict::inconclusive) << id << ": " << claims.at(id).value;
  EXPECT_NE(claims.at("4a").value.find("no scatter estimate"), std::string::npos);
  // The fits have their own scatter: a power law over 3 pressures is decided.
  EXPECT_EQ(claims.at("1").verdict, Verdict::supported);
}

TEST(Claims, ASeriesNotRunIsInconclusiveAndSaysSo) {
  Synthetic s;
  s.deposition = false;
  const auto claims = by_id(s.rows());
  EXPECT_EQ(claims.at("3").verdict, Verdict::inconclusive);
  EXPECT_NE(claims.at("3").reason.find("no deposition series"), std::string::npos);
  EXPECT_EQ(claims.at("5a").verdict, Verdict::inconclusive);
}

TEST(Claims, EffectsBeyondTheSeedScatterContradict) {
  Synthetic s;
  s.dense_angle_factor = 0.5; // dense G0 +50 % from 0 to 90 deg
  s.loose_shape = {{1.0, 3.5}, {1.5, 4.5}, {2.0, 4.0}, {2.5, 3.6}}; // loose G0 falls from AR 1.5
  s.dense_shape = {{1.0, 6.0}, {1.5, 5.0}, {2.5, 5.0}};             // dense G0 falls from AR 1.0
  const auto claims = by_id(s.rows());
  EXPECT_EQ(claims.at("3").verdict, Verdict::contradicted) << claims.at("3").value;
  EXPECT_EQ(claims.at("4a").verdict, Verdict::contradicted) << claims.at("4a").value;
  EXPECT_EQ(claims.at("4b").verdict, Verdict::contradicted) << claims.at("4b").value;
}

TEST(Claims, ADifferenceWithinTheSeedScatterIsInconclusive) {
  Synthetic s;
  // Loose G0 rises by 2 % from AR 1.5 to 2.5 while the seeds scatter by 20 %.
  s.loose_shape = {{1.0, 3.5}, {1.5, 4.5}, {2.5, 4.59}};
  s.loose_shape_noise = [](int seed) { return 0.2 * (seed - 2); };
  const auto claims = by_id(s.rows());
  EXPECT_EQ(claims.at("4b").verdict, Verdict::inconclusive) << claims.at("4b").value;
}

} // namespace
} // namespace g0lab::study
