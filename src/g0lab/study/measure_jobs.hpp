// The measurements of a prepared specimen folder: `analyse` (microstructure), `probe`
// (dynamic small-strain probe) and `stiffness` (linear response). Both read DIR/specimen,
// DIR/summary.json and DIR/input.json and write their JSON atomically beside them.
#pragma once

#include "g0lab/core/reporter.hpp"
#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/protocol/probe.hpp"
#include "g0lab/report/analysis_report.hpp"
#include "g0lab/report/probe_report.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace g0lab::study {

struct ProbeOptions {
  int axis = 2;
  // A periodic specimen: simple shear in which x_a moves with x_b instead (ProbeSettings::shear).
  std::optional<std::array<int, 2>> shear;
  double strain_rate = 5e-4; // 1/s
  std::vector<double> gamma_levels{1e-6};
  bool check_rate = false;      // repeat at half the rate and compare G0
  double rate_tolerance = 0.01; // warn above this relative G0 change
  // Warn when the secant G0 differs from the least-squares one by more than this: a linear
  // response has them equal (dense 4000-clump specimens: 0.4 %, loose: 2.6 %).
  double linearity_tolerance = 0.05;
  // Creep holds of ProbeSettings::hold_steps allowed before the probe gives up on a creeping
  // specimen (loose elongated clumps creep longest).
  int max_holds = 10;
  // Still creeping after them: probe anyway, with the creep's uncertainty
  // (ProbeSettings::probe_creeping), or fail the probe.
  bool probe_creeping = true;
  ProbeConditioning conditioning; // off: the reference protocol
};

// Microstructure of the specimen as prepared -> DIR/analysis.json.
AnalysisReport analyse_directory(const std::filesystem::path& dir);

// Probe -> DIR/probe.json (probe_<axis>.json for x and y, probe_shear_<ab>.json for simple
// shear) and DIR/probe.csv (likewise).
// Its stages report to `reporter` as task "probe <axis>", with a warning for a response that is
// not small-strain or (check_rate) not quasi-static.
ProbeReport probe_directory(const std::filesystem::path& dir, const ProbeOptions& options,
                            Reporter& reporter);

// The state file in DIR that a linear solve measures: probe_start (written by the dynamic probe
// once its creep holds have passed) where it exists, so that both measure the same state, else
// the prepared specimen.
std::string stiffness_state(const std::filesystem::path& dir);

// The linear solve of DIR: loads that state and writes DIR/stiffness.json, and for a periodic
// specimen its cell's stiffness tensor (the report's tensor) to DIR/tensor.json.
linear::StiffnessReport stiffness_of_directory(const std::filesystem::path& dir,
                                               const linear::StiffnessOptions& options);

} // namespace g0lab::study
