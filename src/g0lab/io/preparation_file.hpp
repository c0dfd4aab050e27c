// summary.json: a prepared specimen (PreparationReport) with its state measures, and what the
// probe and a study read back from it. The one place that names its keys.
#pragma once

#include "g0lab/report/preparation_report.hpp"

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace g0lab::io {

// The state measures (io/results.hpp), the specimen's identification (clumps, template, seed,
// frictions, p0_kPa, orientation), and the preparation's steps, stages, time step and wall time.
nlohmann::json to_json(const PreparationReport& report);

// What the probe and a study read back from summary.json.
struct StoredPreparation {
  double e0 = 0.0, cn_particle = 0.0, cn_sphere = 0.0, cn_particle_mech = 0.0, cn_sphere_mech = 0.0,
         orientation_anisotropy = 0.0, contact_normal_anisotropy = 0.0;
  std::int64_t steps = 0;
  std::string method = "servo"; // files older than the record of it were all prepared so
  double wall_time_s = 0.0;
  std::string continued_from;                       // empty: generated
  double confining_pressure = 0.0, time_step = 0.0; // Pa, s
};
StoredPreparation read_preparation_file(const std::filesystem::path& path);

} // namespace g0lab::io
