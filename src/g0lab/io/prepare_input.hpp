// The [specimen], [material] and [preparation] sections: parsed, validated and resolved to SI.
#pragma once

#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/shape/clump_template.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace g0lab::io {

struct SpecimenInput {
  GenerationSettings generation;
  double aspect_ratio = 1.5;
  int subspheres = 0;                       // 0: the protocol's count for the aspect ratio
  std::vector<std::vector<double>> spheres; // user template [x, y, z, r] in mm (overrides AR)
  double equivalent_radius = 1e-3;          // m
};

struct PrepareInput {
  SpecimenInput specimen;
  Material material;
  PreparationSettings preparation;
};

// Reads the three sections of `root` (other top-level sections are the caller's business).
PrepareInput read_prepare_input(const toml::table& root);

// A specimen file (`g0lab prepare`): only the three sections, and [specimen] is required, so
// that an empty or mistyped file is refused rather than read as the defaults.
PrepareInput read_specimen_file(const std::string& path);
// The clump template the specimen section asks for.
shape::ClumpTemplate make_template(const SpecimenInput& specimen);
// Its number of subspheres, without building it (a user sphere list would run the union
// integrator).
std::size_t subspheres_per_clump(const SpecimenInput& specimen);
// Every resolved setting, in the units of the input keys (written beside the results).
nlohmann::json to_json(const PrepareInput& input);

// What the measurements of a specimen folder read back from its input.json: how the preparation
// stepped it (skin in m, servo gain, largest wall strain rate in 1/s), as they must step it too.
struct StoredStepping {
  double skin = 0.0, servo_gain = 0.0, max_strain_rate = 0.0;
};
StoredStepping read_stepping(const std::filesystem::path& input_json);

} // namespace g0lab::io
