#include "g0lab/io/result_rows.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/atomic_file.hpp"
#include "g0lab/io/results.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace g0lab::io {

namespace {

using nlohmann::json;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

template <class T> json or_null(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

// The columns of one row, and whether any asked for since the last found() is there: the group
// they belong to is in the row.
class ColumnReader {
public:
  explicit ColumnReader(const json& row) : row_(row) {}

  const json* find(const char* key) {
    const auto it = row_.find(key);
    if (it == row_.end())
      return nullptr;
    found_ = true;
    return &*it;
  }
  std::optional<double> optional_number(const char* key) {
    const json* v = find(key);
    return v && !v->is_null() ? std::optional(v->get<double>()) : std::nullopt;
  }
  double number(const char* key) { return optional_number(key).value_or(nan); }
  std::optional<std::string> optional_text(const char* key) {
    const json* v = find(key);
    return v && !v->is_null() ? std::optional(v->get<std::string>()) : std::nullopt;
  }
  template <class T> T value(const char* key, T fallback) {
    const json* v = find(key);
    return v ? v->get<T>() : fallback;
  }
  bool found() { return std::exchange(found_, false); }

private:
  const json& row_;
  bool found_ = false;
};

// The tensor columns' names, each with its member, in the order of the CSV.
struct TensorColumn {
  const char* name;
  std::array<double, 3> TensorColumns::*values;
  int index;
};
constexpr std::array<TensorColumn, 12> tensor_columns{{
    {"E_x_MPa", &TensorColumns::young, 0},
    {"E_y_MPa", &TensorColumns::young, 1},
    {"E_z_MPa", &TensorColumns::young, 2},
    {"G_yz_MPa", &TensorColumns::shear, 0},
    {"G_xz_MPa", &TensorColumns::shear, 1},
    {"G_xy_MPa", &TensorColumns::shear, 2},
    {"E_x_coulomb_MPa", &TensorColumns::young_coulomb, 0},
    {"E_y_coulomb_MPa", &TensorColumns::young_coulomb, 1},
    {"E_z_coulomb_MPa", &TensorColumns::young_coulomb, 2},
    {"G_yz_coulomb_MPa", &TensorColumns::shear_coulomb, 0},
    {"G_xz_coulomb_MPa", &TensorColumns::shear_coulomb, 1},
    {"G_xy_coulomb_MPa", &TensorColumns::shear_coulomb, 2},
}};

std::string near_limit_column(std::size_t k) {
  return "near_limit_" + near_limit_suffix(k);
}
std::string near_limit_kt_column(std::size_t k) {
  return "near_limit_kt_" + near_limit_suffix(k);
}

void add_friction(json& j, const FrictionColumns& f) {
  const json m = to_json(f.friction);
  j["limit_state"] = f.state;
  j["mobilised_friction_mean"] = m.at("mean");
  j["mobilised_friction_bin_edges"] = m.at("bin_edges");
  j["mobilised_friction_histogram"] = m.at("histogram");
  for (std::size_t k = 0; k < MobilisedFriction::tolerances.size(); ++k)
    for (const std::string& column : {near_limit_column(k), near_limit_kt_column(k)})
      j[column] = m.at(column);
}

ResultRow row_from_json(const json& j) {
  if (!j.is_object())
    throw RunError("result rows: every row must be a JSON object");
  ColumnReader c(j);
  ResultRow r;
  r.series = c.value("series", std::string());
  r.sweep = c.value("sweep", std::string());
  r.density = c.value("density", std::string());
  r.measurement = c.value("measurement", r.measurement);
  r.specimen = c.value("specimen", std::string());
  r.aspect_ratio = c.number("aspect_ratio");
  r.friction_prep = c.number("friction_prep");
  r.p0_kPa = c.number("p0_kPa");
  r.deposition_angle_deg = c.optional_number("deposition_angle_deg");
  r.particles = c.value("particles", 0);
  r.periodic = c.value("boundary", std::string("walls")) == "periodic";
  r.seed = c.value("seed", std::uint64_t{0});
  r.error = c.optional_text("error");
  if (const json* h = c.find("orientation_histogram"))
    r.orientation_histogram = *h;
  r.g0_mpa = c.optional_number("G0_MPa");
  r.nu0 = c.optional_number("nu0");
  r.not_elastic = c.optional_text("not_elastic");
  r.measure_wall_time_s = c.optional_number("measure_wall_time_s");
  c.found(); // those are every row's; a group below is in the row when any of its columns is

  PreparedColumns p;
  p.e0 = c.number("e0");
  p.cn_particle = c.number("cn_particle");
  p.cn_sphere = c.number("cn_sphere");
  p.cn_particle_mech = c.number("cn_particle_mech");
  p.cn_sphere_mech = c.number("cn_sphere_mech");
  p.orientation_anisotropy = c.number("orientation_anisotropy");
  p.contact_normal_anisotropy = c.number("contact_normal_anisotropy");
  p.steps = c.value("steps", p.steps);
  p.method = c.value("preparation_method", p.method);
  p.wall_time_s = c.number("prepare_wall_time_s");
  p.continued_from = c.value("continued_from", std::string());
  if (c.found())
    r.prepared = p;

  FrictionColumns f;
  f.state = c.value("limit_state", std::string());
  f.friction.mean = c.number("mobilised_friction_mean");
  f.friction.histogram = c.value("mobilised_friction_histogram", f.friction.histogram);
  for (std::size_t k = 0; k < MobilisedFriction::tolerances.size(); ++k) {
    f.friction.fraction_near_limit[k] = c.number(near_limit_column(k).c_str());
    f.friction.stiffness_fraction_near_limit[k] = c.number(near_limit_kt_column(k).c_str());
  }
  if (c.found())
    r.friction = f;

  StartColumns s;
  s.e0 = c.number("e0_start");
  s.cn_particle = c.number("cn_particle_start");
  s.cn_sphere = c.number("cn_sphere_start");
  const bool start = c.found();
  HeldColumns h;
  h.crept_per_s = c.optional_number("crept_per_s");
  if (start)
    h.start = s;
  if (c.found() || start)
    r.held = h;

  ProbeColumns probe;
  probe.sliding_fraction = c.number("sliding_fraction");
  probe.g0_secant_mpa = c.number("G0_secant_MPa");
  probe.small_strain = c.value("small_strain", probe.small_strain);
  probe.drift_holds = c.value("drift_holds", probe.drift_holds);
  probe.g0_creep_uncertainty_mpa = c.optional_number("G0_creep_uncertainty_MPa");
  probe.rate_change = c.optional_number("rate_change");
  if (c.found())
    r.probe = probe;

  SolveColumns solve;
  solve.state = c.value("state", std::string());
  solve.slip_converged = c.value("slip_converged", solve.slip_converged);
  if (const auto g0 = c.optional_number("G0_prestress_MPa"))
    solve.prestress = linear::Moduli{*g0, c.number("nu0_prestress")};
  const bool any_solve = c.found();
  TensorColumns tensor;
  for (const TensorColumn& t : tensor_columns)
    (tensor.*t.values)[t.index] = c.number(t.name);
  tensor.zener = c.number("zener_ratio");
  tensor.affine_shear_ratio = c.number("affine_shear_ratio");
  if (c.found())
    solve.tensor = tensor;
  if (any_solve || solve.tensor)
    r.solve = solve;
  return r;
}

} // namespace

json to_json(const ResultRow& r) {
  json j = {{"series", r.series},
            {"sweep", r.sweep},
            {"density", r.density},
            {"measurement", r.measurement},
            {"specimen", r.specimen},
            {"aspect_ratio", r.aspect_ratio},
            {"orientation", r.deposition_angle_deg ? "deposition" : "random"},
            {"deposition_angle_deg", or_null(r.deposition_angle_deg)},
            {"friction_prep", r.friction_prep},
            {"p0_kPa", r.p0_kPa},
            {"particles", r.particles},
            {"boundary", r.periodic ? "periodic" : "walls"},
            {"seed", r.seed},
            {"G0_MPa", or_null(r.g0_mpa)},
            {"nu0", or_null(r.nu0)},
            {"not_elastic", or_null(r.not_elastic)}};
  if (r.error)
    j["error"] = *r.error;
  if (const auto& p = r.prepared) {
    j["e0"] = p->e0;
    j["cn_particle"] = p->cn_particle;
    j["cn_sphere"] = p->cn_sphere;
    j["cn_particle_mech"] = p->cn_particle_mech;
    j["cn_sphere_mech"] = p->cn_sphere_mech;
    j["orientation_anisotropy"] = p->orientation_anisotropy;
    j["contact_normal_anisotropy"] = p->contact_normal_anisotropy;
    j["steps"] = p->steps;
    j["preparation_method"] = p->method;
    j["prepare_wall_time_s"] = p->wall_time_s;
    if (!p->continued_from.empty())
      j["continued_from"] = p->continued_from;
  }
  if (r.orientation_histogram)
    j["orientation_histogram"] = *r.orientation_histogram;
  if (r.friction)
    add_friction(j, *r.friction);
  if (const auto& h = r.held) {
    j["crept_per_s"] = or_null(h->crept_per_s);
    if (const auto& s = h->start) {
      j["e0_start"] = s->e0;
      j["cn_particle_start"] = s->cn_particle;
      j["cn_sphere_start"] = s->cn_sphere;
    }
  }
  if (r.measure_wall_time_s)
    j["measure_wall_time_s"] = *r.measure_wall_time_s;
  if (const auto& p = r.probe) {
    j["sliding_fraction"] = p->sliding_fraction;
    j["G0_secant_MPa"] = p->g0_secant_mpa;
    j["small_strain"] = p->small_strain;
    j["drift_holds"] = p->drift_holds;
    j["G0_creep_uncertainty_MPa"] = or_null(p->g0_creep_uncertainty_mpa);
    if (p->rate_change)
      j["rate_change"] = *p->rate_change;
  }
  if (const auto& s = r.solve) {
    j["state"] = s->state;
    j["slip_converged"] = s->slip_converged;
    if (s->prestress) {
      j["G0_prestress_MPa"] = s->prestress->g0;
      j["nu0_prestress"] = s->prestress->nu0;
    }
    if (const auto& t = s->tensor) {
      for (const TensorColumn& c : tensor_columns)
        j[c.name] = ((*t).*c.values)[c.index];
      j["zener_ratio"] = t->zener;
      j["affine_shear_ratio"] = t->affine_shear_ratio;
    }
  }
  return j;
}

json to_json(const std::vector<ResultRow>& rows) {
  json out = json::array();
  for (const ResultRow& row : rows)
    out.push_back(to_json(row));
  return out;
}

std::vector<ResultRow> result_rows_from_json(const json& rows) {
  if (!rows.is_array())
    throw RunError("result rows: they must be a JSON array");
  std::vector<ResultRow> out;
  for (const json& row : rows)
    out.push_back(row_from_json(row));
  return out;
}

double number(const ResultRow& r, std::string_view column) {
  const auto prepared = [&](double PreparedColumns::*m) {
    return r.prepared ? (*r.prepared).*m : nan;
  };
  if (column == "aspect_ratio")
    return r.aspect_ratio;
  if (column == "friction_prep")
    return r.friction_prep;
  if (column == "p0_kPa")
    return r.p0_kPa;
  if (column == "deposition_angle_deg")
    return r.deposition_angle_deg.value_or(nan);
  if (column == "particles")
    return r.particles;
  if (column == "periodic")
    return r.periodic ? 1.0 : 0.0;
  if (column == "G0_MPa")
    return r.g0_mpa.value_or(nan);
  if (column == "nu0")
    return r.nu0.value_or(nan);
  if (column == "e0")
    return prepared(&PreparedColumns::e0);
  if (column == "cn_particle")
    return prepared(&PreparedColumns::cn_particle);
  if (column == "cn_sphere")
    return prepared(&PreparedColumns::cn_sphere);
  if (column == "cn_particle_mech")
    return prepared(&PreparedColumns::cn_particle_mech);
  if (column == "cn_sphere_mech")
    return prepared(&PreparedColumns::cn_sphere_mech);
  if (column == "sliding_fraction")
    return r.probe ? r.probe->sliding_fraction : nan;
  const TensorColumns* tensor = r.solve && r.solve->tensor ? &*r.solve->tensor : nullptr;
  for (const TensorColumn& t : tensor_columns)
    if (column == t.name)
      return tensor ? (tensor->*t.values)[t.index] : nan;
  if (column == "zener_ratio")
    return tensor ? tensor->zener : nan;
  if (column == "affine_shear_ratio")
    return tensor ? tensor->affine_shear_ratio : nan;
  for (std::size_t k = 0; k < MobilisedFriction::tolerances.size(); ++k) {
    if (column == near_limit_column(k))
      return r.friction ? r.friction->friction.fraction_near_limit[k] : nan;
    if (column == near_limit_kt_column(k))
      return r.friction ? r.friction->friction.stiffness_fraction_near_limit[k] : nan;
  }
  throw std::logic_error(fmt::format("result rows have no numeric column '{}'", column));
}

void write_results_csv(const std::vector<ResultRow>& rows, const std::filesystem::path& path) {
  std::vector<std::string> columns = {"series",
                                      "sweep",
                                      "density",
                                      "measurement",
                                      "specimen",
                                      "aspect_ratio",
                                      "orientation",
                                      "deposition_angle_deg",
                                      "friction_prep",
                                      "preparation_method",
                                      "p0_kPa",
                                      "particles",
                                      "boundary",
                                      "seed",
                                      "e0",
                                      "cn_particle",
                                      "cn_sphere",
                                      "cn_particle_mech",
                                      "cn_sphere_mech",
                                      "orientation_anisotropy",
                                      "e0_start",
                                      "cn_particle_start",
                                      "cn_sphere_start",
                                      "G0_MPa",
                                      "nu0",
                                      "G0_prestress_MPa",
                                      "nu0_prestress",
                                      "E_x_MPa",
                                      "E_y_MPa",
                                      "E_z_MPa",
                                      "G_yz_MPa",
                                      "G_xz_MPa",
                                      "G_xy_MPa",
                                      "zener_ratio",
                                      "E_x_coulomb_MPa",
                                      "E_y_coulomb_MPa",
                                      "E_z_coulomb_MPa",
                                      "G_yz_coulomb_MPa",
                                      "G_xz_coulomb_MPa",
                                      "G_xy_coulomb_MPa",
                                      "affine_shear_ratio",
                                      "small_strain",
                                      "crept_per_s",
                                      "G0_creep_uncertainty_MPa",
                                      "not_elastic",
                                      "sliding_fraction",
                                      "limit_state",
                                      "mobilised_friction_mean",
                                      "near_limit_0.1pct",
                                      "near_limit_1pct",
                                      "near_limit_5pct",
                                      "near_limit_kt_0.1pct",
                                      "near_limit_kt_1pct",
                                      "near_limit_kt_5pct",
                                      "prepare_wall_time_s",
                                      "measure_wall_time_s",
                                      "error"};
  // The tensor's columns only where a row has them: a walled study's table stays as it was.
  if (std::none_of(rows.begin(), rows.end(),
                   [](const ResultRow& r) { return r.solve && r.solve->tensor; }))
    std::erase_if(columns, [](const std::string& c) {
      return c == "zener_ratio" || c == "affine_shear_ratio" ||
             std::any_of(tensor_columns.begin(), tensor_columns.end(),
                         [&](const TensorColumn& t) { return c == t.name; });
    });
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c)
    out += (c ? "," : "") + columns[c];
  out += "\n";
  for (const ResultRow& r : rows) {
    const json row = to_json(r);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c)
        out += ",";
      if (!row.contains(columns[c]) || row[columns[c]].is_null())
        continue;
      const auto& v = row[columns[c]];
      out += v.is_string() ? csv_field(v.get<std::string>()) : v.dump();
    }
    out += "\n";
  }
  write_atomically(path, out);
}

} // namespace g0lab::io
