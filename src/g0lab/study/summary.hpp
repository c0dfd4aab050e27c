// Aggregates over realizations: the result rows of a study grouped by condition (series, sweep
// value, density, measurement), each quantity summarised over its seeds by n, mean, standard
// deviation and standard error of the mean.
#pragma once

#include "g0lab/io/result_rows.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace g0lab::study {

// The sample statistics of n values; std (n - 1 in the denominator) and sem = std / sqrt(n) are
// NaN for n < 2, where no scatter can be estimated.
struct Statistic {
  int n = 0;
  double mean = 0, std = 0, sem = 0;
};

Statistic statistic_of(const std::vector<double>& values);

// The quantities summarised for every condition, by their column names (io::number).
const std::vector<std::string>& summary_quantities();
// And the cell tensor's columns, summarised too where a row has them (periodic specimens).
const std::vector<std::string>& tensor_quantities();

struct Condition {
  std::string series, sweep, density, measurement;
  // The swept parameter's value (p0 in kPa, friction, angle in degrees, AR, particles); none for
  // the random orientation of a deposition sweep, and for base and seed sweeps, whose whole
  // series is one condition.
  std::optional<double> value;
  std::string label;         // the value as a figure or table shows it ("45", "random", "all")
  int realizations = 0;      // rows in the condition
  int failed = 0;            // of them, rows with an error
  std::vector<double> seeds; // of the rows, in order
  std::map<std::string, Statistic> statistics; // by quantity
};

// Conditions in order of first appearance in the rows.
std::vector<Condition> summarise(const std::vector<io::ResultRow>& rows);

// The condition whose series, density and measurement match, with the given sweep value (none for
// random/base/seed); nullptr when the study has no such condition.
const Condition* find_condition(const std::vector<Condition>& conditions, const std::string& series,
                                const std::string& density, const std::string& measurement,
                                std::optional<double> value);

nlohmann::json summary_json(const std::vector<Condition>& conditions);

// summary.csv: a row per condition; per quantity its n, mean, std and sem (empty where NaN).
std::string summary_csv(const std::vector<Condition>& conditions);

} // namespace g0lab::study
