// stiffness.json: the linear solve's report (linear::StiffnessReport, moduli in MPa) with the
// state it measured, and what a study reads back from it. The one place that names its keys.
#pragma once

#include "g0lab/linear/stiffness_solver.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace g0lab::io {

// Top level: "G0_MPa", "nu0", the elastic and (with prestress) the prestressed answer of the
// first axis; per axis ("x", "y", "z") every answer of linear::AxisStiffness ("_tangent",
// "_no_slip", "_secant" of the path, "path_*", "_prestress_tangent", ...); the normal-stiffness
// block ("normal_stiffness_MPa", rows i, columns j); the options; the network's size and cost.
nlohmann::json to_json(const linear::StiffnessReport& report);

// Writes DIR/stiffness.json atomically: the report and `state`, the state file it measured.
void write_stiffness_file(const linear::StiffnessReport& report, const std::string& state,
                          const std::filesystem::path& path);

// Writes DIR/tensor.json atomically: a periodic specimen's stiffness tensor (linear::CellTensor)
// of `state`, the relaxed, the coulomb (its columns at the strain -`strain`) and the affine 6x6
// ("C_MPa", Voigt order xx, yy, zz, yz, xz, xy) each with its engineering constants, and the
// network's size and cost.
void write_tensor_file(const linear::CellTensor& tensor, const std::string& state, double strain,
                       const std::filesystem::path& path);

struct TensorColumns;
// What a study's rows take from a tensor.json (NaN for what a file of an older version lacks).
TensorColumns read_tensor_columns(const std::filesystem::path& path);

// What a study reads back from a stiffness.json (of this version or an older one).
struct StoredStiffness {
  std::string state = "specimen";
  // Whether its followed path had the geometric stiffness and the sliding within an increment
  // (files of older versions lack both).
  bool current_path_model = false;
  bool periodic = false; // of a periodic specimen, its cell's probes (and tensor.json beside it)
  double strain = -1.0;
  int path_steps = -1;
  std::optional<bool> prestress;
  std::vector<int> axes = linear::StiffnessOptions{}.axes;
  double g0_mpa = 0.0, nu0 = 0.0; // NaN where the file has null
  bool slip_converged = true;
  std::optional<linear::Moduli> prestress_mpa, elastic_mpa; // g0 in MPa
  double solve_time_s = 0.0;
};
StoredStiffness read_stiffness_file(const std::filesystem::path& path);

} // namespace g0lab::io
