// Least-squares fits of the reference protocol (DESIGN.md section 1): the power law G0 = A p0^n,
// linear fits of G0/p0^(1/3) against the coordination numbers, power fits of nu0.
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

namespace g0lab::study {

struct LinearFit {
  double slope, intercept, r2;
  int points;
};

// y = slope x + intercept; r2 = 1 - SSres/SStot (1 when all y are equal, as the fit is exact).
// Throws RunError for fewer than 2 points, mismatched lengths, non-finite values or all-equal x.
LinearFit fit_linear(const std::vector<double>& xs, const std::vector<double>& ys);

struct PowerFit {
  double coefficient, exponent;
  double r2;        // of log y against log x, the space the fit minimises in
  double r2_linear; // of y against A x^n in the original space
  int points;
};

// y = coefficient x^exponent by least squares on log y against log x. Throws RunError as
// fit_linear does, and for any x or y that is not positive.
PowerFit fit_power(const std::vector<double>& xs, const std::vector<double>& ys);

// The protocol's fits from result rows (the "rows" array of results.json). Returns an object with
// "G0_vs_p0" (per density), "G0norm_vs_cn_particle", "G0norm_vs_cn_sphere", "nu0_vs_cn_particle"
// and "nu0_vs_G0norm"; a fit that cannot be made is {"error": "..."}. Rows of one measurement are
// fitted together: the top-level fits use "measurement" (probe when present, else the first
// measurement found), and when rows hold several measurements "by_measurement" has the fits of
// each. Throws RunError only when rows is not an array of objects.
nlohmann::json study_fits(const nlohmann::json& rows);

} // namespace g0lab::study
