// Least-squares fits of the reference protocol (DESIGN.md section 1): the power law G0 = A p0^n,
// linear fits of G0/p0^(1/3) against the coordination numbers, power fits of nu0.
#pragma once

#include "g0lab/io/result_rows.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace g0lab::study {

struct LinearFit {
  double slope, intercept, r2;
  // Standard errors from the residual scatter, s^2 = SSres / (points - 2); NaN for 2 points.
  double slope_se, intercept_se;
  int points;
};

// y = slope x + intercept; r2 = 1 - SSres/SStot (1 when all y are equal, as the fit is exact).
// Throws RunError for fewer than 2 points, mismatched lengths, non-finite values or all-equal x.
LinearFit fit_linear(const std::vector<double>& xs, const std::vector<double>& ys);

struct PowerFit {
  double coefficient, exponent;
  // From the log-space fit; the coefficient's by the delta method, A * se(ln A).
  double coefficient_se, exponent_se;
  double r2;        // of log y against log x, the space the fit minimises in
  double r2_linear; // of y against A x^n in the original space
  int points;
};

// y = coefficient x^exponent by least squares on log y against log x. Throws RunError as
// fit_linear does, and for any x or y that is not positive.
PowerFit fit_power(const std::vector<double>& xs, const std::vector<double>& ys);

// The rows of one measurement that the fits across a study use: one per specimen (the first),
// since series that share a specimen list it once each.
std::vector<const io::ResultRow*> specimen_rows(const std::vector<io::ResultRow>& rows,
                                                const std::string& measurement);

// The measurement the top-level fits use: "probe" when the rows hold one, else the first named.
std::string primary_measurement(const std::vector<io::ResultRow>& rows);

// G0 / p0^(1/3) of a row in MPa / kPa^(1/3); NaN when G0 or p0 is missing.
double g0_norm(const io::ResultRow& row);

// The protocol's fits from result rows (the "rows" of results.json). Returns an object with
// "G0_vs_p0" (per density), "G0norm_vs_cn_particle", "G0norm_vs_cn_sphere", "nu0_vs_cn_particle"
// and "nu0_vs_G0norm"; a fit that cannot be made is {"error": "..."}. Rows of one measurement are
// fitted together: the top-level fits use "measurement" (probe when present, else the first
// measurement found), and when rows hold several measurements "by_measurement" has the fits of
// each.
nlohmann::json study_fits(const std::vector<io::ResultRow>& rows);

} // namespace g0lab::study
