#include "g0lab/study/summary.hpp"

#include "g0lab/io/results.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace g0lab::study {

using nlohmann::json;

namespace {

// The value of the row's swept parameter, by the sweep's name (see study_plan.cpp).
std::optional<double> sweep_value(const io::ResultRow& row) {
  static const std::map<std::string, std::string> key_of = {
      {"p0", "p0_kPa"},
      {"friction", "friction_prep"},
      {"deposition_angle", "deposition_angle_deg"},
      {"aspect_ratio", "aspect_ratio"},
      {"particles", "particles"},
      {"boundary", "periodic"}};
  const auto key = key_of.find(row.sweep);
  if (key == key_of.end())
    return std::nullopt;
  const double value = io::number(row, key->second);
  return std::isnan(value) ? std::nullopt : std::optional(value);
}

std::string label_of(const std::string& sweep, std::optional<double> value) {
  if (value && sweep == "boundary")
    return *value > 0 ? "periodic" : "walls";
  if (value)
    return fmt::format("{:g}", *value);
  return sweep == "deposition_angle" ? "random" : "all";
}

json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

std::string csv_number(double v) {
  return std::isfinite(v) ? json(v).dump() : "";
}

} // namespace

Statistic statistic_of(const std::vector<double>& values) {
  Statistic s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.std = s.sem = std::nan("");
    return s;
  }
  for (double v : values)
    s.mean += v / s.n;
  if (s.n < 2) {
    s.std = s.sem = std::nan("");
    return s;
  }
  double ss = 0;
  for (double v : values)
    ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / (s.n - 1));
  s.sem = s.std / std::sqrt(static_cast<double>(s.n));
  return s;
}

const std::vector<std::string>& summary_quantities() {
  static const std::vector<std::string> names = {
      "e0",     "cn_particle", "cn_sphere",        "cn_particle_mech", "cn_sphere_mech",
      "G0_MPa", "nu0",         "sliding_fraction", "near_limit_1pct",  "near_limit_kt_1pct"};
  return names;
}

const std::vector<std::string>& tensor_quantities() {
  static const std::vector<std::string> names = {
      "E_x_MPa",          "E_y_MPa",           "E_z_MPa",          "G_yz_MPa",
      "G_xz_MPa",         "G_xy_MPa",          "zener_ratio",      "E_x_coulomb_MPa",
      "E_y_coulomb_MPa",  "E_z_coulomb_MPa",   "G_yz_coulomb_MPa", "G_xz_coulomb_MPa",
      "G_xy_coulomb_MPa", "affine_shear_ratio"};
  return names;
}

namespace {

// The quantities of a summary: the tensor's too where a condition has them.
std::vector<std::string> quantities_of(bool tensor) {
  std::vector<std::string> out = summary_quantities();
  if (tensor)
    out.insert(out.end(), tensor_quantities().begin(), tensor_quantities().end());
  return out;
}

} // namespace

std::vector<Condition> summarise(const std::vector<io::ResultRow>& rows) {
  const std::vector<std::string> quantities = quantities_of(std::any_of(
      rows.begin(), rows.end(), [](const io::ResultRow& r) { return r.solve && r.solve->tensor; }));
  std::vector<Condition> conditions;
  std::vector<std::map<std::string, std::vector<double>>> values;
  for (const io::ResultRow& row : rows) {
    Condition key;
    key.series = row.series;
    key.sweep = row.sweep;
    key.density = row.density;
    key.measurement = row.measurement;
    key.value = sweep_value(row);
    std::size_t i = 0;
    while (i < conditions.size() &&
           !(conditions[i].series == key.series && conditions[i].density == key.density &&
             conditions[i].measurement == key.measurement && conditions[i].value == key.value))
      ++i;
    if (i == conditions.size()) {
      key.label = label_of(key.sweep, key.value);
      conditions.push_back(key);
      values.emplace_back();
    }
    Condition& c = conditions[i];
    ++c.realizations;
    c.failed += row.error.has_value();
    c.seeds.push_back(static_cast<double>(row.seed));
    for (const auto& q : quantities)
      if (const double v = io::number(row, q); !std::isnan(v))
        values[i][q].push_back(v);
  }
  for (std::size_t i = 0; i < conditions.size(); ++i)
    for (const auto& q : quantities)
      conditions[i].statistics[q] = statistic_of(values[i][q]);
  return conditions;
}

const Condition* find_condition(const std::vector<Condition>& conditions, const std::string& series,
                                const std::string& density, const std::string& measurement,
                                std::optional<double> value) {
  for (const auto& c : conditions)
    if (c.series == series && c.density == density && c.measurement == measurement &&
        c.value == value)
      return &c;
  return nullptr;
}

json summary_json(const std::vector<Condition>& conditions) {
  json out = json::array();
  for (const auto& c : conditions) {
    json entry = {{"series", c.series},
                  {"sweep", c.sweep},
                  {"density", c.density},
                  {"measurement", c.measurement},
                  {"value", c.value ? json(*c.value) : json(nullptr)},
                  {"label", c.label},
                  {"realizations", c.realizations},
                  {"failed", c.failed},
                  {"seeds", c.seeds}};
    for (const auto& [q, s] : c.statistics)
      entry["statistics"][q] = {{"n", s.n},
                                {"mean", number_or_null(s.mean)},
                                {"std", number_or_null(s.std)},
                                {"sem", number_or_null(s.sem)}};
    out.push_back(entry);
  }
  return out;
}

std::string summary_csv(const std::vector<Condition>& conditions) {
  const std::vector<std::string> quantities =
      quantities_of(std::any_of(conditions.begin(), conditions.end(), [](const Condition& c) {
        return c.statistics.contains(tensor_quantities().front());
      }));
  std::string out = "series,sweep,density,measurement,value,realizations,failed";
  for (const auto& q : quantities)
    out += fmt::format(",{0}_n,{0}_mean,{0}_std,{0}_sem", q);
  out += "\n";
  for (const auto& c : conditions) {
    out += fmt::format("{},{},{},{},{},{},{}", io::csv_field(c.series), io::csv_field(c.sweep),
                       io::csv_field(c.density), io::csv_field(c.measurement),
                       io::csv_field(c.label), c.realizations, c.failed);
    for (const auto& q : quantities) {
      const Statistic& s = c.statistics.at(q);
      out += fmt::format(",{},{},{},{}", s.n, csv_number(s.mean), csv_number(s.std),
                         csv_number(s.sem));
    }
    out += "\n";
  }
  return out;
}

} // namespace g0lab::study
