#include "g0lab/study/claims.hpp"

#include "g0lab/study/fits.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <fmt/format.h>

namespace g0lab::study {

using nlohmann::json;

namespace {

// Thresholds of the rules (docs/studies.md, "Claims"). "Hardly changes" allows 10 % between the
// largest and smallest mean G0 over the angles, 5 % for CN-particle, which the reference study
// reports as nearly constant; a fit "holds" at R^2 >= 0.95 for a power law over a decade of
// pressure, a linear trend at R^2 >= 0.8.
constexpr double g0_angle_ratio = 1.10;
constexpr double cn_angle_ratio = 1.05;
constexpr double flat_cn_change = 0.05;
constexpr double power_law_r2 = 0.95;
constexpr double power_law_r2_fails = 0.80;
constexpr double linear_r2 = 0.80;
constexpr double nu0_power_r2 = 0.5;
constexpr double near_minus_one = 0.25;
constexpr int bootstrap_resamples = 2000;

std::string show(Estimate e) {
  if (!std::isfinite(e.value))
    return "n/a";
  if (!std::isfinite(e.se))
    return fmt::format("{:.4g} (no scatter estimate)", e.value);
  return fmt::format("{:.4g} ± {:.2g}", e.value, e.se);
}

json estimate_json(Estimate e) {
  return {{"value", std::isfinite(e.value) ? json(e.value) : json(nullptr)},
          {"se", std::isfinite(e.se) ? json(e.se) : json(nullptr)}};
}

// Estimates of sums a1 m1 + a2 m2 + ... of independent means: se^2 = sum a_i^2 se_i^2.
Estimate combine(const std::vector<std::pair<double, Estimate>>& terms) {
  Estimate sum{0, 0};
  for (const auto& [a, e] : terms) {
    sum.value += a * e.value;
    sum.se += a * a * e.se * e.se;
  }
  sum.se = std::sqrt(sum.se);
  return sum;
}

// The ratio of two independent means, its error by the delta method.
Estimate ratio(Estimate a, Estimate b) {
  const double r = a.value / b.value;
  return {r, std::abs(r) * std::hypot(a.se / a.value, b.se / b.value)};
}

// What a claim is checked on: the primary measurement's rows and conditions.
struct Data {
  const std::vector<io::ResultRow>& rows;
  const std::vector<Condition>& conditions;
  std::string measurement;

  // The first series of the study with this sweep, or "".
  std::string series_of(const std::string& sweep) const {
    for (const io::ResultRow& row : rows)
      if (row.sweep == sweep)
        return row.series;
    return {};
  }

  const Condition* at(const std::string& series, const std::string& density,
                      std::optional<double> value) const {
    return find_condition(conditions, series, density, measurement, value);
  }

  // Conditions with a sweep value (not random), in order of value.
  std::vector<const Condition*> swept(const std::string& series, const std::string& density) const {
    std::vector<const Condition*> out;
    for (const auto& c : conditions)
      if (c.series == series && c.density == density && c.measurement == measurement && c.value)
        out.push_back(&c);
    std::sort(out.begin(), out.end(),
              [](const Condition* a, const Condition* b) { return *a->value < *b->value; });
    return out;
  }

  // (x, y) of every realization of a series (and density, unless empty) with both values.
  std::pair<std::vector<double>, std::vector<double>> points(const std::string& series,
                                                             const std::string& density,
                                                             const char* x, const char* y,
                                                             double min_x = -INFINITY) const {
    std::vector<double> xs, ys;
    for (const io::ResultRow& row : rows) {
      if (row.series != series || row.measurement != measurement ||
          (!density.empty() && row.density != density))
        continue;
      const double xv = io::number(row, x), yv = io::number(row, y);
      if (std::isfinite(xv) && std::isfinite(yv) && xv >= min_x) {
        xs.push_back(xv);
        ys.push_back(yv);
      }
    }
    return {xs, ys};
  }
};

Estimate mean_of(const Condition& c, const std::string& quantity) {
  const Statistic& s = c.statistics.at(quantity);
  return {s.mean, s.sem};
}

int distinct(std::vector<double> xs) {
  std::sort(xs.begin(), xs.end());
  return static_cast<int>(std::unique(xs.begin(), xs.end()) - xs.begin());
}

Claim new_claim(std::string id, std::string statement, std::string measure) {
  return {std::move(id), std::move(statement), std::move(measure), "", Verdict::inconclusive, "",
          json::object()};
}

std::string missing_series(const std::string& sweep) {
  static const std::map<std::string, std::string> name = {{"p0", "pressure"},
                                                          {"friction", "density"},
                                                          {"deposition_angle", "deposition"},
                                                          {"aspect_ratio", "shape"}};
  return fmt::format("no {} series (sweep = \"{}\") in the study", name.at(sweep), sweep);
}

// One density's part of a claim: its verdict and its value.
struct Part {
  Verdict verdict;
  std::string value;
};

Claim not_run(Claim claim, const std::string& what);

// A claim made for dense and for loose specimens on the first series of `sweep`: `part` gives
// each density's verdict and value (and may add to the claim's numbers); the claim is supported
// when both parts are, contradicted when either is. Not run without such a series.
template <class PartOf>
Claim per_density(const Data& d, Claim claim, const std::string& sweep, PartOf part) {
  const std::string series = d.series_of(sweep);
  if (series.empty())
    return not_run(claim, missing_series(sweep));
  std::vector<Verdict> verdicts;
  std::vector<std::string> values;
  for (const std::string density : {"dense", "loose"}) {
    Part p = part(series, density, claim.numbers);
    verdicts.push_back(p.verdict);
    values.push_back(std::move(p.value));
  }
  claim.verdict = all_of(verdicts);
  claim.value = fmt::format("{}", fmt::join(values, "; "));
  return claim;
}

Claim not_run(Claim claim, const std::string& what) {
  claim.verdict = Verdict::inconclusive;
  claim.value = "n/a";
  claim.reason = what;
  return claim;
}

// 1. G0 = A p0^n, dense and loose.
Claim power_law_in_p0(const Data& d) {
  Claim claim =
      new_claim("1", "G0 = A p0^n holds for dense and for loose specimens",
                "power-law fit of G0 against p0 over the pressure series, every realization: A, n "
                "and R^2 (log space) per density");
  claim.reason = fmt::format("supported when R^2 >= {} and n > 0 for both densities, "
                             "contradicted when R^2 < {} for either",
                             power_law_r2, power_law_r2_fails);
  return per_density(
      d, claim, "p0",
      [&](const std::string& series, const std::string& density, json& numbers) -> Part {
        const auto [xs, ys] = d.points(series, density, "p0_kPa", "G0_MPa");
        if (distinct(xs) < 3)
          return {Verdict::inconclusive, density + ": fewer than 3 pressures measured"};
        const PowerFit f = fit_power(xs, ys);
        numbers[density] = {{"A", estimate_json({f.coefficient, f.coefficient_se})},
                            {"n", estimate_json({f.exponent, f.exponent_se})},
                            {"r2", f.r2},
                            {"points", f.points}};
        return {f.r2 < power_law_r2_fails
                    ? Verdict::contradicted
                    : (f.r2 >= power_law_r2 ? exceeds({f.exponent, f.exponent_se}, 0)
                                            : Verdict::inconclusive),
                fmt::format("{}: A = {}, n = {}, R^2 = {:.3f} ({} points)", density,
                            show({f.coefficient, f.coefficient_se}),
                            show({f.exponent, f.exponent_se}), f.r2, f.points)};
      });
}

// 2. G0 falls linearly as e0 rises over the density series.
Claim linear_in_e0(const Data& d) {
  Claim claim =
      new_claim("2", "at 500 kPa, G0 falls linearly as e0 rises over the density series",
                "linear fit of G0 against e0 over the density series (sweep = \"friction\"), every "
                "realization: slope and R^2");
  const std::string series = d.series_of("friction");
  if (series.empty())
    return not_run(claim, missing_series("friction"));
  const auto [xs, ys] = d.points(series, "", "e0", "G0_MPa");
  if (xs.size() < 3 || distinct(xs) < 2)
    return not_run(claim, "fewer than 3 measured specimens in the density series");
  const LinearFit f = fit_linear(xs, ys);
  const Verdict slope = falls_below({f.slope, f.slope_se}, 0);
  claim.verdict = slope == Verdict::supported && f.r2 < linear_r2 ? Verdict::inconclusive : slope;
  claim.value = fmt::format("slope {} MPa per unit e0, R^2 = {:.3f} ({} points)",
                            show({f.slope, f.slope_se}), f.r2, f.points);
  claim.reason = fmt::format("supported when the slope is below 0 by 2 standard errors and R^2 >= "
                             "{}; contradicted when it is above 0 by 2 standard errors",
                             linear_r2);
  claim.numbers = {
      {"slope", estimate_json({f.slope, f.slope_se})}, {"r2", f.r2}, {"points", f.points}};
  return claim;
}

// The ratio of the largest to the smallest mean of a quantity over a sweep's conditions.
struct Spread {
  Estimate ratio;
  const Condition* lowest = nullptr;
  const Condition* highest = nullptr;
  int conditions = 0; // with a mean
};

Spread spread_of(const std::vector<const Condition*>& conditions, const std::string& quantity) {
  Spread s;
  for (const Condition* c : conditions) {
    const double m = c->statistics.at(quantity).mean;
    if (!std::isfinite(m))
      continue;
    ++s.conditions;
    if (!s.lowest || m < s.lowest->statistics.at(quantity).mean)
      s.lowest = c;
    if (!s.highest || m > s.highest->statistics.at(quantity).mean)
      s.highest = c;
  }
  if (s.lowest)
    s.ratio = ratio(mean_of(*s.highest, quantity), mean_of(*s.lowest, quantity));
  return s;
}

// 3 and 5a: a quantity hardly changes with the deposition angle (and, for G0, the random
// specimen lies within the angles' range).
Claim angle_independence(const Data& d, const std::string& id, const std::string& quantity,
                         const std::string& name, double max_ratio, bool check_random) {
  Claim claim =
      new_claim(id,
                check_random ? name + " hardly changes with the deposition angle, and the random "
                                      "specimen lies within the angles' range"
                             : name + " hardly changes with the deposition angle",
                fmt::format("max/min of the mean {} over the angles, dense and loose{}", name,
                            check_random ? "; the random specimen's mean against that range" : ""));
  claim.reason = fmt::format(
      "supported when max/min is below {} by 2 standard errors{}, for both densities; "
      "contradicted when it is above {} by 2 standard errors{}",
      max_ratio, check_random ? " and the random mean lies inside [min, max]" : "", max_ratio,
      check_random ? ", or the random mean lies outside by 2 standard errors" : "");
  return per_density(
      d, claim, "deposition_angle",
      [&](const std::string& series, const std::string& density, json& numbers) -> Part {
        const Spread s = spread_of(d.swept(series, density), quantity);
        if (s.conditions < 2)
          return {Verdict::inconclusive, density + ": fewer than 2 angles measured"};
        std::vector<Verdict> of_density = {falls_below(s.ratio, max_ratio)};
        std::string value =
            fmt::format("{}: max/min {} ({} at {} deg, {} at {} deg)", density, show(s.ratio),
                        show(mean_of(*s.highest, quantity)), s.highest->label,
                        show(mean_of(*s.lowest, quantity)), s.lowest->label);
        numbers[density] = {{"max_over_min", estimate_json(s.ratio)},
                            {"highest_angle", *s.highest->value},
                            {"lowest_angle", *s.lowest->value}};
        if (check_random) {
          const Condition* random = d.at(series, density, std::nullopt);
          if (!random || !std::isfinite(random->statistics.at(quantity).mean)) {
            of_density.push_back(Verdict::inconclusive);
            value += ", random not measured";
          } else {
            const Estimate r = mean_of(*random, quantity);
            const Estimate lo = mean_of(*s.lowest, quantity), hi = mean_of(*s.highest, quantity);
            // Inside the range supports; outside by more than 2 standard errors contradicts.
            Verdict v = Verdict::supported;
            if (r.value < lo.value)
              v = exceeds(combine({{1, lo}, {-1, r}}), 0) == Verdict::supported
                      ? Verdict::contradicted
                      : Verdict::inconclusive;
            if (r.value > hi.value)
              v = exceeds(combine({{1, r}, {-1, hi}}), 0) == Verdict::supported
                      ? Verdict::contradicted
                      : Verdict::inconclusive;
            of_density.push_back(v);
            value += fmt::format(", random {}", show(r));
            numbers[density]["random"] = estimate_json(r);
          }
        }
        return {all_of(of_density), value};
      });
}

// 4. G0 against AR: dense rises then levels off from 1.5; loose keeps rising to 2.5.
Claim g0_against_ar(const Data& d, const std::string& density) {
  const bool dense = density == "dense";
  Claim claim =
      new_claim(dense ? "4a" : "4b",
                dense ? "dense: G0 rises with AR, then levels off for AR >= 1.5"
                      : "loose: G0 keeps rising from AR 1.0 to 2.5",
                "mean G0 at AR 1.0, 1.5 and 2.5 of the shape series: the change d1 from 1.0 to 1.5 "
                "against the change d2 from 1.5 to 2.5");
  const std::string series = d.series_of("aspect_ratio");
  if (series.empty())
    return not_run(claim, missing_series("aspect_ratio"));
  const Condition* c10 = d.at(series, density, 1.0);
  const Condition* c15 = d.at(series, density, 1.5);
  const Condition* c25 = d.at(series, density, 2.5);
  if (!c10 || !c15 || !c25)
    return not_run(claim, density + " specimens at AR 1.0, 1.5 and 2.5 are needed");
  const Estimate g10 = mean_of(*c10, "G0_MPa"), g15 = mean_of(*c15, "G0_MPa"),
                 g25 = mean_of(*c25, "G0_MPa");
  if (!std::isfinite(g10.value) || !std::isfinite(g15.value) || !std::isfinite(g25.value))
    return not_run(claim, density + " G0 is missing at AR 1.0, 1.5 or 2.5");
  const Estimate d1 = combine({{1, g15}, {-1, g10}});
  const Estimate d2 = combine({{1, g25}, {-1, g15}});
  claim.value = fmt::format("G0 {} / {} / {} MPa at AR 1.0 / 1.5 / 2.5: d1 = {}, d2 = {}",
                            show(g10), show(g15), show(g25), show(d1), show(d2));
  claim.numbers = {{"G0_ar1.0", estimate_json(g10)},
                   {"G0_ar1.5", estimate_json(g15)},
                   {"G0_ar2.5", estimate_json(g25)},
                   {"d1", estimate_json(d1)},
                   {"d2", estimate_json(d2)}};
  if (dense) {
    // Levels off: |d2| < d1 / 2, as two independent-mean combinations d2 -+ d1/2.
    const Estimate rises_on = combine({{1, g25}, {-1.5, g15}, {0.5, g10}});    // d2 - d1/2
    const Estimate falls_back = combine({{1, g25}, {-0.5, g15}, {-0.5, g10}}); // d2 + d1/2
    claim.verdict = all_of({exceeds(d1, 0), falls_below(rises_on, 0), exceeds(falls_back, 0)});
    claim.reason = "supported when d1 > 0 and |d2| < d1/2, each by 2 standard errors; "
                   "contradicted when d1 < 0, d2 > d1/2 or d2 < -d1/2 by 2 standard errors";
  } else {
    claim.verdict = all_of({exceeds(d1, 0), exceeds(d2, 0)});
    claim.reason = "supported when d1 > 0 and d2 > 0 by 2 standard errors; contradicted when "
                   "either is below 0 by 2 standard errors";
  }
  return claim;
}

// 5b. Dense CN-particle is flat from AR 1.75.
Claim flat_cn_from_ar(const Data& d) {
  Claim claim =
      new_claim("5b", "dense: CN-particle is flat against AR from AR 1.75",
                "linear fit of CN-particle against AR over the dense shape series with AR >= 1.75, "
                "every realization: the change across that range relative to the mean CN-particle");
  const std::string series = d.series_of("aspect_ratio");
  if (series.empty())
    return not_run(claim, missing_series("aspect_ratio"));
  const auto [xs, ys] = d.points(series, "dense", "aspect_ratio", "cn_particle", 1.75);
  if (distinct(xs) < 2 || xs.size() < 3)
    return not_run(claim, "dense specimens at 2 or more AR >= 1.75 (3 or more realizations) are "
                          "needed");
  const LinearFit f = fit_linear(xs, ys);
  const double range =
      *std::max_element(xs.begin(), xs.end()) - *std::min_element(xs.begin(), xs.end());
  const double mean = statistic_of(ys).mean;
  const Estimate change{f.slope * range / mean, f.slope_se * range / mean};
  claim.verdict = lies_within(change, -flat_cn_change, flat_cn_change);
  claim.value = fmt::format("relative change {} over AR {:g} to {:g} (mean CN-particle {:.3f}, "
                            "{} points)",
                            show(change), *std::min_element(xs.begin(), xs.end()),
                            *std::max_element(xs.begin(), xs.end()), mean, f.points);
  claim.reason = fmt::format("supported when the change lies within +-{} by 2 standard errors, "
                             "contradicted when it lies outside by 2 standard errors",
                             flat_cn_change);
  claim.numbers = {{"relative_change", estimate_json(change)}, {"points", f.points}};
  return claim;
}

// 5c. CN-sphere rises faster with AR than CN-particle.
Claim cn_sphere_rises_faster(const Data& d) {
  Claim claim =
      new_claim("5c", "against AR, CN-sphere rises faster than CN-particle",
                "slope of (CN-sphere - CN-particle) against AR over the shape series, every "
                "realization, per density: the difference of the two slopes");
  claim.reason = "supported when the slope difference is above 0 by 2 standard errors for both "
                 "densities; contradicted when it is below 0 by 2 standard errors for either";
  return per_density(
      d, claim, "aspect_ratio",
      [&](const std::string& series, const std::string& density, json& numbers) -> Part {
        auto [xs, sphere] = d.points(series, density, "aspect_ratio", "cn_sphere");
        const auto [xp, particle] = d.points(series, density, "aspect_ratio", "cn_particle");
        if (distinct(xs) < 2 || xs.size() < 3 || xp != xs)
          return {Verdict::inconclusive, density + ": fewer than 3 specimens over 2 AR"};
        for (std::size_t i = 0; i < sphere.size(); ++i)
          sphere[i] -= particle[i];
        const LinearFit f = fit_linear(xs, sphere);
        numbers[density] = {{"slope_difference", estimate_json({f.slope, f.slope_se})},
                            {"points", f.points}};
        return {exceeds({f.slope, f.slope_se}, 0),
                fmt::format("{}: {} per unit AR", density, show({f.slope, f.slope_se}))};
      });
}

// 6. G0/p0^(1/3) is linear in CN-particle, with a higher R^2 than against CN-sphere. The
// uncertainty of the R^2 difference is a bootstrap over specimens (fixed generator seed, so the
// verdict is reproducible).
Claim g0norm_linear_in_cn(const Data& d) {
  Claim claim =
      new_claim("6",
                "G0/p0^(1/3) is linear in CN-particle, with a higher R^2 than against "
                "CN-sphere",
                "R^2 of the linear fits of G0/p0^(1/3) against CN-particle and against CN-sphere "
                "over every specimen; their difference, with a bootstrap standard error");
  std::vector<double> cp, cs, g;
  for (const io::ResultRow* row : specimen_rows(d.rows, d.measurement)) {
    const double p = io::number(*row, "cn_particle"), s = io::number(*row, "cn_sphere"),
                 y = g0_norm(*row);
    if (std::isfinite(p) && std::isfinite(s) && std::isfinite(y)) {
      cp.push_back(p);
      cs.push_back(s);
      g.push_back(y);
    }
  }
  if (cp.size() < 4 || distinct(cp) < 2 || distinct(cs) < 2)
    return not_run(claim, "fewer than 4 measured specimens");
  const double r2p = fit_linear(cp, g).r2, r2s = fit_linear(cs, g).r2;
  std::mt19937_64 generator(20261216);
  std::uniform_int_distribution<std::size_t> pick(0, cp.size() - 1);
  std::vector<double> differences;
  for (int k = 0; k < bootstrap_resamples; ++k) {
    std::vector<double> bp, bs, bg;
    for (std::size_t i = 0; i < cp.size(); ++i) {
      const std::size_t j = pick(generator);
      bp.push_back(cp[j]);
      bs.push_back(cs[j]);
      bg.push_back(g[j]);
    }
    if (distinct(bp) < 2 || distinct(bs) < 2)
      continue; // a resample with one x value has no fit
    differences.push_back(fit_linear(bp, bg).r2 - fit_linear(bs, bg).r2);
  }
  const Estimate difference{r2p - r2s, statistic_of(differences).std};
  const Verdict better = exceeds(difference, 0);
  claim.verdict = better == Verdict::supported && r2p < linear_r2 ? Verdict::inconclusive : better;
  claim.value = fmt::format("R^2 {:.3f} against CN-particle, {:.3f} against CN-sphere: difference "
                            "{} ({} specimens)",
                            r2p, r2s, show(difference), cp.size());
  claim.reason = fmt::format("supported when the difference is above 0 by 2 bootstrap standard "
                             "errors and R^2 against CN-particle >= {}; contradicted when it is "
                             "below 0 by 2 standard errors",
                             linear_r2);
  claim.numbers = {{"r2_cn_particle", r2p},
                   {"r2_cn_sphere", r2s},
                   {"difference", estimate_json(difference)},
                   {"specimens", cp.size()}};
  return claim;
}

// 7a and 7b: power laws of nu0 over every specimen.
Claim nu0_power_law(const Data& d, bool against_g0norm) {
  Claim claim = new_claim(
      against_g0norm ? "7b" : "7a",
      against_g0norm ? "nu0 against G0/p0^(1/3) is a power law with an exponent near -1"
                     : "nu0 falls with CN-particle as a power law",
      against_g0norm ? "exponent of the power fit of nu0 against G0/p0^(1/3) over every specimen"
                     : "exponent and R^2 of the power fit of nu0 against CN-particle over every "
                       "specimen");
  std::vector<double> xs, ys;
  for (const io::ResultRow* row : specimen_rows(d.rows, d.measurement)) {
    const double x = against_g0norm ? g0_norm(*row) : io::number(*row, "cn_particle");
    const double y = io::number(*row, "nu0");
    if (std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0) {
      xs.push_back(x);
      ys.push_back(y);
    }
  }
  if (xs.size() < 3 || distinct(xs) < 2)
    return not_run(claim, "fewer than 3 specimens with positive nu0");
  const PowerFit f = fit_power(xs, ys);
  const Estimate n{f.exponent, f.exponent_se};
  if (against_g0norm) {
    claim.verdict = lies_within(n, -1 - near_minus_one, -1 + near_minus_one);
    claim.reason = fmt::format("supported when the exponent lies within -1 +- {} by 2 standard "
                               "errors, contradicted when it lies outside by 2 standard errors",
                               near_minus_one);
  } else {
    const Verdict falls = falls_below(n, 0);
    claim.verdict =
        falls == Verdict::supported && f.r2 < nu0_power_r2 ? Verdict::inconclusive : falls;
    claim.reason = fmt::format("supported when the exponent is below 0 by 2 standard errors and "
                               "R^2 >= {}; contradicted when it is above 0 by 2 standard errors",
                               nu0_power_r2);
  }
  claim.value = fmt::format("nu0 = {} x^{}, R^2 = {:.3f} ({} specimens)",
                            show({f.coefficient, f.coefficient_se}), show(n), f.r2, f.points);
  claim.numbers = {{"coefficient", estimate_json({f.coefficient, f.coefficient_se})},
                   {"exponent", estimate_json(n)},
                   {"r2", f.r2},
                   {"points", f.points}};
  return claim;
}

} // namespace

std::string verdict_name(Verdict v) {
  switch (v) {
  case Verdict::supported:
    return "supported";
  case Verdict::contradicted:
    return "contradicted";
  case Verdict::inconclusive:
    break;
  }
  return "inconclusive";
}

Verdict exceeds(Estimate e, double bound) {
  if (!std::isfinite(e.value) || !std::isfinite(e.se))
    return Verdict::inconclusive;
  if (e.value - 2 * e.se > bound)
    return Verdict::supported;
  if (e.value + 2 * e.se < bound)
    return Verdict::contradicted;
  return Verdict::inconclusive;
}

Verdict falls_below(Estimate e, double bound) {
  return exceeds({-e.value, e.se}, -bound);
}

Verdict lies_within(Estimate e, double lo, double hi) {
  if (!std::isfinite(e.value) || !std::isfinite(e.se))
    return Verdict::inconclusive;
  if (e.value - 2 * e.se >= lo && e.value + 2 * e.se <= hi)
    return Verdict::supported;
  if (e.value + 2 * e.se < lo || e.value - 2 * e.se > hi)
    return Verdict::contradicted;
  return Verdict::inconclusive;
}

Verdict all_of(const std::vector<Verdict>& parts) {
  if (std::find(parts.begin(), parts.end(), Verdict::contradicted) != parts.end())
    return Verdict::contradicted;
  const bool every = !parts.empty() && std::all_of(parts.begin(), parts.end(), [](Verdict v) {
    return v == Verdict::supported;
  });
  return every ? Verdict::supported : Verdict::inconclusive;
}

std::vector<Claim> check_claims(const std::vector<io::ResultRow>& rows,
                                const std::vector<Condition>& conditions) {
  const Data d{rows, conditions, primary_measurement(rows)};
  return {power_law_in_p0(d),
          linear_in_e0(d),
          angle_independence(d, "3", "G0_MPa", "G0", g0_angle_ratio, true),
          g0_against_ar(d, "dense"),
          g0_against_ar(d, "loose"),
          angle_independence(d, "5a", "cn_particle", "CN-particle", cn_angle_ratio, false),
          flat_cn_from_ar(d),
          cn_sphere_rises_faster(d),
          g0norm_linear_in_cn(d),
          nu0_power_law(d, false),
          nu0_power_law(d, true)};
}

json claims_json(const std::vector<Claim>& claims) {
  json out = json::array();
  for (const auto& c : claims)
    out.push_back({{"id", c.id},
                   {"claim", c.statement},
                   {"measure", c.measure},
                   {"value", c.value},
                   {"verdict", verdict_name(c.verdict)},
                   {"rule", c.reason},
                   {"numbers", c.numbers}});
  return out;
}

} // namespace g0lab::study
