#include "g0lab/study/fits.hpp"

#include "g0lab/core/error.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace g0lab::study {
namespace {

using nlohmann::json;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

void check_points(const std::vector<double>& xs, const std::vector<double>& ys,
                  const std::string& fit) {
  if (xs.size() != ys.size())
    throw RunError(fit + ": " + std::to_string(xs.size()) + " x values but " +
                   std::to_string(ys.size()) + " y values");
  if (xs.size() < 2)
    throw RunError(fit + ": needs at least 2 points, got " + std::to_string(xs.size()));
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i]))
      throw RunError(fit + ": point " + std::to_string(i) + " is not finite (x = " + number(xs[i]) +
                     ", y = " + number(ys[i]) + ")");
}

double r_squared(double ss_res, double ss_tot) {
  // Constant data is reproduced exactly by a flat line, so the fit explains all of it.
  return ss_tot > 0 ? 1 - ss_res / ss_tot : 1.0;
}

// Least squares on checked points, with centred sums to keep the slope accurate far from x = 0.
LinearFit least_squares(const std::vector<double>& xs, const std::vector<double>& ys,
                        const std::string& fit) {
  bool distinct = false;
  for (double x : xs)
    distinct = distinct || x != xs.front();
  if (!distinct)
    throw RunError(fit + ": all " + std::to_string(xs.size()) +
                   " x values are equal; a fit needs at least two distinct x");
  const double n = static_cast<double>(xs.size());
  double x_mean = 0, y_mean = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    x_mean += xs[i] / n;
    y_mean += ys[i] / n;
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    sxx += (xs[i] - x_mean) * (xs[i] - x_mean);
    sxy += (xs[i] - x_mean) * (ys[i] - y_mean);
  }
  LinearFit result{};
  result.slope = sxy / sxx;
  result.intercept = y_mean - result.slope * x_mean;
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double residual = ys[i] - (result.slope * xs[i] + result.intercept);
    ss_res += residual * residual;
    ss_tot += (ys[i] - y_mean) * (ys[i] - y_mean);
  }
  result.r2 = r_squared(ss_res, ss_tot);
  result.points = static_cast<int>(xs.size());
  const double variance = n > 2 ? ss_res / (n - 2) : std::nan("");
  result.slope_se = std::sqrt(variance / sxx);
  result.intercept_se = std::sqrt(variance * (1 / n + x_mean * x_mean / sxx));
  return result;
}

using io::ResultRow;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// NaN where the row has no such number (a measurement that failed, no summary.json).
double p0(const ResultRow& row) {
  return row.p0_kPa;
}
double g0(const ResultRow& row) {
  return row.g0_mpa.value_or(nan);
}
double nu0(const ResultRow& row) {
  return row.nu0.value_or(nan);
}
double cn_particle(const ResultRow& row) {
  return row.prepared ? row.prepared->cn_particle : nan;
}
double cn_sphere(const ResultRow& row) {
  return row.prepared ? row.prepared->cn_sphere : nan;
}

using Getter = double (*)(const ResultRow&);

// Rows grouped by a label, groups in order of first appearance.
struct Groups {
  std::vector<std::string> labels;
  std::vector<std::vector<const ResultRow*>> rows;

  void add(const std::string& label, const ResultRow* row) {
    std::size_t i = 0;
    while (i < labels.size() && labels[i] != label)
      ++i;
    if (i == labels.size()) {
      labels.push_back(label);
      rows.emplace_back();
    }
    rows[i].push_back(row);
  }
};

struct Series {
  std::vector<double> xs, ys;
  int skipped = 0;
};

// Points of the rows that have both values; with skip_nonpositive_y, rows whose y is not positive
// cannot enter a log-space fit and are counted instead.
Series collect(const std::vector<const ResultRow*>& rows, Getter x, Getter y,
               bool skip_nonpositive_y) {
  Series series;
  for (const ResultRow* row : rows) {
    const double xv = x(*row), yv = y(*row);
    if (std::isnan(xv) || std::isnan(yv))
      continue;
    if (skip_nonpositive_y && yv <= 0) {
      ++series.skipped;
      continue;
    }
    series.xs.push_back(xv);
    series.ys.push_back(yv);
  }
  return series;
}

// A standard error that cannot be estimated (2 points) is written as null, not as NaN.
json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json linear_json(const Series& s, const std::string& name, const std::string& y_name,
                 const std::string& x_name, const std::string& units) {
  try {
    const LinearFit f = fit_linear(s.xs, s.ys);
    const std::string sign = f.intercept < 0 ? " - " : " + ";
    return {{"slope", f.slope},
            {"slope_se", finite_or_null(f.slope_se)},
            {"intercept", f.intercept},
            {"intercept_se", finite_or_null(f.intercept_se)},
            {"r2", f.r2},
            {"points", f.points},
            {"units", units},
            {"equation", y_name + " = " + number(f.slope) + " " + x_name + sign +
                             number(std::abs(f.intercept))}};
  } catch (const RunError& e) {
    return {{"error", name + ": " + e.what()}};
  }
}

json power_json(const Series& s, const std::string& name, const std::string& y_name,
                const std::string& x_term, const std::string& units, bool report_skipped) {
  json result;
  try {
    const PowerFit f = fit_power(s.xs, s.ys);
    result = {{"coefficient", f.coefficient},
              {"coefficient_se", finite_or_null(f.coefficient_se)},
              {"exponent", f.exponent},
              {"exponent_se", finite_or_null(f.exponent_se)},
              {"r2", f.r2},
              {"r2_linear", f.r2_linear},
              {"points", f.points},
              {"units", units},
              {"equation",
               y_name + " = " + number(f.coefficient) + " " + x_term + "^" + number(f.exponent)}};
  } catch (const RunError& e) {
    result = {{"error", name + ": " + e.what()}};
  }
  if (report_skipped)
    result["skipped"] = s.skipped;
  return result;
}

json g0_vs_p0(const std::vector<const ResultRow*>& rows) {
  Groups densities;
  for (const ResultRow* row : rows)
    if (row->sweep == "p0")
      densities.add(row->density.empty() ? "unlabelled" : row->density, row);
  if (densities.labels.empty())
    return {{"error", "G0_vs_p0: no rows with sweep \"p0\""}};
  json result = json::object();
  for (std::size_t i = 0; i < densities.labels.size(); ++i) {
    const std::string& density = densities.labels[i];
    result[density] = power_json(collect(densities.rows[i], p0, g0, false), "G0_vs_p0 " + density,
                                 "G0", "p0", "G0 in MPa, p0 in kPa", false);
  }
  return result;
}

// One row per specimen (the first): series that share a specimen (the base specimen of the
// shape, density and deposition sweeps) list it once each, and counting it once per series
// would weight it in the fits across the study.
std::vector<const ResultRow*> one_per_specimen(const std::vector<const ResultRow*>& rows) {
  std::vector<const ResultRow*> unique;
  std::set<std::string> seen;
  for (const ResultRow* row : rows) {
    if (row->specimen.empty() || seen.insert(row->specimen).second)
      unique.push_back(row);
  }
  return unique;
}

json fits_of(const std::vector<const ResultRow*>& all_rows) {
  const std::string norm_units = "G0/p0^(1/3) in MPa/kPa^(1/3)";
  json fits;
  fits["G0_vs_p0"] = g0_vs_p0(all_rows); // the p0 sweep's own rows
  const std::vector<const ResultRow*> rows = one_per_specimen(all_rows);
  fits["G0norm_vs_cn_particle"] =
      linear_json(collect(rows, cn_particle, g0_norm, false), "G0norm_vs_cn_particle",
                  "G0/p0^(1/3)", "CN_particle", norm_units);
  fits["G0norm_vs_cn_sphere"] =
      linear_json(collect(rows, cn_sphere, g0_norm, false), "G0norm_vs_cn_sphere", "G0/p0^(1/3)",
                  "CN_sphere", norm_units);
  fits["nu0_vs_cn_particle"] = power_json(collect(rows, cn_particle, nu0, true),
                                          "nu0_vs_cn_particle", "nu0", "CN_particle", "", true);
  fits["nu0_vs_G0norm"] = power_json(collect(rows, g0_norm, nu0, true), "nu0_vs_G0norm", "nu0",
                                     "(G0/p0^(1/3))", norm_units, true);
  return fits;
}

} // namespace

double g0_norm(const ResultRow& row) {
  const double p = p0(row);
  return p > 0 ? g0(row) / std::cbrt(p) : std::nan("");
}

std::vector<const ResultRow*> specimen_rows(const std::vector<ResultRow>& rows,
                                            const std::string& measurement) {
  std::vector<const ResultRow*> of_measurement;
  for (const ResultRow& row : rows)
    if (row.measurement == measurement)
      of_measurement.push_back(&row);
  return one_per_specimen(of_measurement);
}

std::string primary_measurement(const std::vector<ResultRow>& rows) {
  std::string first;
  for (const ResultRow& row : rows) {
    if (row.measurement == "probe")
      return row.measurement;
    if (first.empty())
      first = row.measurement;
  }
  return first.empty() ? "probe" : first;
}

LinearFit fit_linear(const std::vector<double>& xs, const std::vector<double>& ys) {
  check_points(xs, ys, "linear fit");
  return least_squares(xs, ys, "linear fit");
}

PowerFit fit_power(const std::vector<double>& xs, const std::vector<double>& ys) {
  const std::string fit = "power fit";
  check_points(xs, ys, fit);
  std::vector<double> log_x, log_y;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (xs[i] <= 0 || ys[i] <= 0)
      throw RunError(fit + ": needs positive values, point " + std::to_string(i) +
                     " has x = " + number(xs[i]) + ", y = " + number(ys[i]));
    log_x.push_back(std::log(xs[i]));
    log_y.push_back(std::log(ys[i]));
  }
  const LinearFit log_fit = least_squares(log_x, log_y, fit);
  PowerFit result{};
  result.coefficient = std::exp(log_fit.intercept);
  result.exponent = log_fit.slope;
  result.coefficient_se = result.coefficient * log_fit.intercept_se;
  result.exponent_se = log_fit.slope_se;
  result.r2 = log_fit.r2;
  result.points = log_fit.points;
  double y_mean = 0;
  for (double y : ys)
    y_mean += y / static_cast<double>(ys.size());
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double residual = ys[i] - result.coefficient * std::pow(xs[i], result.exponent);
    ss_res += residual * residual;
    ss_tot += (ys[i] - y_mean) * (ys[i] - y_mean);
  }
  result.r2_linear = r_squared(ss_res, ss_tot);
  return result;
}

json study_fits(const std::vector<ResultRow>& rows) {
  Groups measurements;
  for (const ResultRow& row : rows)
    measurements.add(row.measurement, &row);
  if (measurements.labels.empty()) {
    json result = fits_of({});
    result["measurement"] = "probe";
    return result;
  }
  std::size_t primary = 0;
  for (std::size_t i = 0; i < measurements.labels.size(); ++i)
    if (measurements.labels[i] == "probe")
      primary = i;
  json result = fits_of(measurements.rows[primary]);
  result["measurement"] = measurements.labels[primary];
  if (measurements.labels.size() > 1)
    for (std::size_t i = 0; i < measurements.labels.size(); ++i)
      result["by_measurement"][measurements.labels[i]] = fits_of(measurements.rows[i]);
  return result;
}

} // namespace g0lab::study
