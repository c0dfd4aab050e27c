// The measurements of a prepared specimen folder: `analyse` (microstructure) and `probe`
// (dynamic small-strain probe). Both read DIR/specimen, DIR/summary.json and DIR/input.json
// and write their JSON atomically beside them.
#pragma once

#include "g0lab/core/reporter.hpp"
#include "g0lab/protocol/probe.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace g0lab::study {

struct ProbeOptions {
  int axis = 2;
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
  ProbeConditioning conditioning; // off: the reference protocol
};

// Microstructure of the specimen as prepared -> DIR/analysis.json.
nlohmann::json analyse_directory(const std::filesystem::path& dir);

// Probe -> DIR/probe.json (probe_<axis>.json for x and y) and DIR/probe.csv (probe_<axis>.csv).
// Its stages report to `reporter` as task "probe <axis>", with a warning for a response that is
// not small-strain or (check_rate) not quasi-static.
nlohmann::json probe_directory(const std::filesystem::path& dir, const ProbeOptions& options,
                               Reporter& reporter);

} // namespace g0lab::study
