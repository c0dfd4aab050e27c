#include "g0lab/io/stiffness_file.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/io/result_rows.hpp"
#include "g0lab/io/results.hpp"

#include <limits>

namespace g0lab::io {

namespace {

nlohmann::json tensor_json(const Eigen::Matrix<double, 6, 6>& c) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    std::vector<double> row(6);
    for (int j = 0; j < 6; ++j)
      row[j] = c(i, j) / 1e6;
    rows.push_back(row);
  }
  const linear::EngineeringConstants e = linear::engineering_constants(c);
  const auto mpa = [](const Vec3& v) {
    return std::vector<double>{v[0] / 1e6, v[1] / 1e6, v[2] / 1e6};
  };
  std::vector<std::vector<double>> poisson(3, std::vector<double>(3));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      poisson[i][j] = e.poisson(i, j);
  return {{"C_MPa", rows},
          {"young_MPa", mpa(e.young)},
          {"shear_MPa_yz_xz_xy", mpa(e.shear)},
          {"poisson_ij", poisson},
          {"triaxial_G0_MPa_xyz", mpa(e.triaxial_g0)},
          {"triaxial_nu0_xyz",
           std::vector<double>{e.triaxial_nu0[0], e.triaxial_nu0[1], e.triaxial_nu0[2]}},
          {"zener_ratio", e.zener}};
}

nlohmann::json to_json_mpa(const std::array<Vec3, 3>& columns) {
  Mat3 m;
  for (int j = 0; j < 3; ++j)
    m.col(j) = columns[j] / 1e6;
  return to_json(m);
}

nlohmann::json axis_json(const linear::AxisStiffness& a) {
  nlohmann::json j = {{"G0_MPa", a.tangent.g0 / 1e6},
                      {"nu0", a.tangent.nu0},
                      {"G0_tangent_MPa", a.tangent.g0 / 1e6},
                      {"nu0_tangent", a.tangent.nu0},
                      {"G0_no_slip_MPa", a.no_slip.g0 / 1e6},
                      {"nu0_no_slip", a.no_slip.nu0},
                      {"sliding_contacts", a.sliding_contacts},
                      {"slip_iterations", a.slip_iterations},
                      {"slip_converged", a.slip_converged},
                      {"floppy_modes", a.floppy_modes},
                      {"contacts_reaching_limit", a.contacts_reaching_limit},
                      {"G0_elastic_MPa", a.elastic.g0 / 1e6},
                      {"nu0_elastic", a.elastic.nu0},
                      {"elastic_prestress", a.elastic_prestress}};
  if (const auto& t = a.prestress_tangent) {
    j["G0_prestress_tangent_MPa"] = t->answer.g0 / 1e6;
    j["nu0_prestress_tangent"] = t->answer.nu0;
    j["prestress_change_tangent"] = t->change;
    j["G0_prestress_no_slip_MPa"] = t->g0_no_slip / 1e6;
    j["sliding_contacts_prestress"] = t->sliding_contacts;
  }
  if (const auto& p = a.path) {
    j.update(to_json(p->fit)); // the answer: G0_MPa, nu0 and the secant moduli of the path
    j["path_increments"] = p->increments;
    j["path_max_sliding_contacts"] = p->max_sliding;
    j["path_converged"] = p->converged;
    if (!p->converged)
      j["path_unconverged_change"] = p->unconverged_change;
    j["path_factorizations"] = p->factorizations;
    j["path_gmres_iterations"] = p->gmres_iterations;
    j["path_lu_factorizations"] = p->lu_factorizations;
  }
  if (const auto& p = a.path_no_prestress) {
    j["G0_path_no_prestress_MPa"] = p->g0 / 1e6;
    j["nu0_path_no_prestress"] = p->nu0;
  }
  if (const auto& p = a.prestress) {
    j["G0_prestress_MPa"] = p->g0 / 1e6;
    j["nu0_prestress"] = p->nu0;
    j["prestress_change"] = a.prestress_change;
  }
  return j;
}

} // namespace

nlohmann::json to_json(const linear::StiffnessReport& r) {
  nlohmann::json report;
  for (const linear::AxisStiffness& a : r.axes)
    report[axis_name(a.axis)] = axis_json(a);
  if (!r.axes.empty()) {
    const nlohmann::json& first = report[axis_name(r.axes.front().axis)];
    report["axis"] = axis_name(r.axes.front().axis);
    for (const char* key : {"G0_MPa", "nu0", "G0_elastic_MPa", "nu0_elastic", "G0_prestress_MPa",
                            "nu0_prestress", "prestress_change"})
      if (first.contains(key))
        report[key] = first[key];
  }
  report["normal_stiffness_MPa"] = to_json_mpa(r.normal);
  report["normal_stiffness_no_slip_MPa"] = to_json_mpa(r.normal_no_slip);
  report["normal_stiffness_sliding_contacts"] = r.normal_sliding;
  report["normal_stiffness_definition"] =
      "d_sigma_i/d_eps_j; column j: uniaxial strain along j, the other four walls fixed";
  if (r.options.prestress)
    report["normal_stiffness_prestress_MPa"] = to_json_mpa(r.normal_prestress);
  report["strain"] = r.options.strain;
  report["path_steps"] = r.options.path_steps;
  report["axes"] = r.options.axes;
  report["slip_converged"] = r.slip_converged();
  report["path_followed"] = r.path_followed();
  report["prestress"] = r.options.prestress;
  report["path_prestress"] = true; // files without it come from a version whose path lacked it
  if (r.tensor) { // files of a periodic specimen without it have the all-sticking tensor's answers
    report["boundary"] = "periodic";
    report["cell_shears"] = r.free_shears ? "stress" : "strain"; // what the triaxial probes held
  }
  report["path_slip_within_step"] = true; // without: contacts slid from the next increment only
  report["rotation_locked"] = r.rotation_locked;
  report["contacts"] = r.contacts;
  report["wall_contacts"] = r.wall_contacts;
  report["contacts_at_limit"] = r.contacts_at_limit;
  report["rattlers_removed"] = r.rattlers_removed;
  report["floppy_modes"] = r.floppy_modes;
  report["dofs"] = r.dofs;
  report["nonzeros"] = r.nonzeros;
  report["factor_nonzeros"] = r.factor_nonzeros;
  report["factorizations"] = r.factorizations;
  report["solve_time_s"] = r.solve_time_s;
  return report;
}

void write_stiffness_file(const linear::StiffnessReport& report, const std::string& state,
                          const std::filesystem::path& path) {
  nlohmann::json j = to_json(report);
  j["state"] = state;
  write_json(j, path);
}

void write_tensor_file(const linear::CellTensor& t, const std::string& state, double strain,
                       const std::filesystem::path& path) {
  write_json({{"state", state},
              {"voigt_order", "xx, yy, zz, yz, xz, xy (engineering shear strains)"},
              {"relaxed", tensor_json(t.relaxed)},
              {"coulomb", tensor_json(t.coulomb)},
              {"coulomb_strain", strain},
              {"coulomb_column_followed", t.followed},
              {"coulomb_tangent_sliding_contacts", t.sliding_contacts},
              {"coulomb_tangent_contacts_reaching_limit", t.contacts_reaching_limit},
              {"slip_converged", t.slip_converged},
              {"affine", tensor_json(t.affine)},
              {"contacts", t.contacts},
              {"contacts_at_limit", t.contacts_at_limit},
              {"rattlers_removed", t.rattlers_removed},
              {"floppy_modes", t.floppy_modes},
              {"dofs", t.dofs},
              {"solve_time_s", t.solve_time_s}},
             path);
}

TensorColumns read_tensor_columns(const std::filesystem::path& path) {
  const nlohmann::json j = read_json(path);
  TensorColumns t;
  const auto three = [&](const char* tensor, const char* key) {
    std::array<double, 3> v;
    v.fill(std::numeric_limits<double>::quiet_NaN());
    if (j.contains(tensor))
      for (int i = 0; i < 3; ++i)
        if (const nlohmann::json& x = j[tensor].at(key).at(i); !x.is_null())
          v[i] = x.get<double>();
    return v;
  };
  t.young = three("relaxed", "young_MPa");
  t.shear = three("relaxed", "shear_MPa_yz_xz_xy");
  t.young_coulomb = three("coulomb", "young_MPa");
  t.shear_coulomb = three("coulomb", "shear_MPa_yz_xz_xy");
  t.zener = number_or_nan(j.at("relaxed"), "zener_ratio");
  const std::array<double, 3> affine = three("affine", "shear_MPa_yz_xz_xy");
  t.affine_shear_ratio =
      (affine[0] + affine[1] + affine[2]) / (t.shear[0] + t.shear[1] + t.shear[2]);
  return t;
}

StoredStiffness read_stiffness_file(const std::filesystem::path& path) {
  const nlohmann::json j = read_json(path);
  StoredStiffness s;
  s.state = j.value("state", s.state);
  s.periodic = j.value("boundary", "walls") == "periodic";
  s.current_path_model =
      j.value("path_prestress", false) && j.value("path_slip_within_step", false);
  s.strain = j.value("strain", s.strain);
  s.path_steps = j.value("path_steps", s.path_steps);
  if (j.contains("prestress"))
    s.prestress = j["prestress"].get<bool>();
  s.axes = j.value("axes", s.axes);
  s.g0_mpa = number_or_nan(j, "G0_MPa");
  s.nu0 = number_or_nan(j, "nu0");
  s.slip_converged = j.value("slip_converged", true);
  if (j.contains("G0_prestress_MPa"))
    s.prestress_mpa =
        linear::Moduli{number_or_nan(j, "G0_prestress_MPa"), number_or_nan(j, "nu0_prestress")};
  if (j.contains("G0_elastic_MPa"))
    s.elastic_mpa =
        linear::Moduli{number_or_nan(j, "G0_elastic_MPa"), number_or_nan(j, "nu0_elastic")};
  s.solve_time_s = j.at("solve_time_s").get<double>();
  return s;
}

} // namespace g0lab::io
