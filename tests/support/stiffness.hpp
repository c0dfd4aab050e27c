// The linear solve's report as stiffness.json has it (moduli in MPa), for tests that check the
// answers through the file's keys.
#pragma once

#include "g0lab/io/stiffness_file.hpp"
#include "g0lab/linear/stiffness_solver.hpp"

namespace g0lab::test {

inline nlohmann::json stiffness_json(const Specimen& specimen,
                                     const linear::StiffnessOptions& options) {
  return io::to_json(linear::stiffness_report(specimen, options));
}

} // namespace g0lab::test
