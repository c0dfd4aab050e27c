// results.json's "rows" and results.csv: a row per specimen, measurement and series it belongs to,
// with the specimen's input, its prepared and held states and the measurement's answer. The study
// writes them (study/study_runner); the fits, the summary and the claims read them back, from a
// results.json of this version or an older one. The one place that names their columns.
#pragma once

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/linear/stiffness_solver.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace g0lab::io {

// The prepared specimen (summary.json); NaN where the file has null.
struct PreparedColumns {
  double e0 = 0.0, cn_particle = 0.0, cn_sphere = 0.0, cn_particle_mech = 0.0, cn_sphere_mech = 0.0,
         orientation_anisotropy = 0.0, contact_normal_anisotropy = 0.0;
  std::int64_t steps = 0;
  std::string method = "servo"; // "preparation_method"
  double wall_time_s = 0.0;     // "prepare_wall_time_s"
  std::string continued_from;   // empty: generated (no column)
};

// The mobilised friction of the state the row's measurements start from.
struct FrictionColumns {
  std::string state;          // "limit_state": "specimen" (as prepared) or "probe_start"
  MobilisedFriction friction; // "mobilised_friction_*", "near_limit_*" (its contacts: no column)
};

// The state the dynamic probe held before it ("e0_start", "cn_particle_start", ...).
struct StartColumns {
  double e0 = 0.0, cn_particle = 0.0, cn_sphere = 0.0;
};

// From probe.json, on every row of its specimen.
struct HeldColumns {
  std::optional<double> crept_per_s; // the drift rate where the held state still crept; else null
  std::optional<StartColumns> start; // none from a probe.json older than its record
};

// The dynamic probe's record beyond G0 and nu0, on its row.
struct ProbeColumns {
  double sliding_fraction = 0.0;
  double g0_secant_mpa = 0.0; // NaN where probe.json has null
  bool small_strain = true;
  int drift_holds = 1;
  std::optional<double> g0_creep_uncertainty_mpa; // null where the held state stopped creeping
  std::optional<double> rate_change;              // of the rate check, where run
};

// A periodic specimen's cell tensor (tensor.json), MPa: the engineering constants of the relaxed
// tensor (every contact sticking) and of the one with the Coulomb limit, the Zener ratio of the
// relaxed one and the affine estimate's mean shear modulus over the relaxed one's.
struct TensorColumns {
  std::array<double, 3> young{}, shear{}; // "E_x_MPa".., "G_yz_MPa", "G_xz_MPa", "G_xy_MPa"
  std::array<double, 3> young_coulomb{},
      shear_coulomb{};             // "E_x_coulomb_MPa".., "G_yz_coulomb_MPa"..
  double zener = 0.0;              // "zener_ratio"
  double affine_shear_ratio = 0.0; // "affine_shear_ratio"
};

// The linear solve's record (stiffness.json), on its row and on its elastic answer's.
struct SolveColumns {
  std::string state; // the state file it measured
  bool slip_converged = true;
  std::optional<linear::Moduli> prestress; // "G0_prestress_MPa" (g0 in MPa), "nu0_prestress"
  std::optional<TensorColumns> tensor;     // a periodic specimen's
};

// A row read back takes NaN for a number it lacks, "" for a text, 0 for a count, and none for a
// group of columns of which it has none (an older version's row, or a file that was missing).
struct ResultRow {
  std::string series, sweep, density;
  std::string measurement = "probe"; // "probe", "linear" or "elastic"; a row naming none: a probe
  std::string specimen;              // its folder
  double aspect_ratio = 0.0, friction_prep = 0.0, p0_kPa = 0.0;
  std::optional<double> deposition_angle_deg; // none: random orientations ("orientation")
  int particles = 0;
  bool periodic = false; // "boundary": "walls" or "periodic"
  std::uint64_t seed = 0;
  std::optional<std::string> error;                    // failed.json's message
  std::optional<PreparedColumns> prepared;             // summary.json
  std::optional<nlohmann::json> orientation_histogram; // analysis.json's, as written there
  std::optional<FrictionColumns> friction;             // none for a frictionless state
  std::optional<HeldColumns> held;                     // probe.json
  // The measurement's answer: none (null) where it was not measured; NaN where its file has null.
  std::optional<double> g0_mpa, nu0;
  std::optional<std::string> not_elastic; // the reasons (study/elastic_checks); null: elastic
  std::optional<double> measure_wall_time_s;
  std::optional<ProbeColumns> probe; // a probe row's
  std::optional<SolveColumns> solve; // a linear or elastic row's
};

// A none and a NaN are both null in results.json.
nlohmann::json to_json(const ResultRow& row);
nlohmann::json to_json(const std::vector<ResultRow>& rows);

// Throws RunError unless `rows` is an array of objects. Columns this version does not know are not
// kept: a results.json keeps its rows as they are in the file.
std::vector<ResultRow> result_rows_from_json(const nlohmann::json& rows);

// A number by its column name ("G0_MPa", "cn_particle", "near_limit_1pct", a sweep's column):
// NaN where the row has none. The summary and the claims name their quantities so.
double number(const ResultRow& row, std::string_view column);

// results.csv: the columns a table needs (no histograms); empty where none, "null" where NaN.
void write_results_csv(const std::vector<ResultRow>& rows, const std::filesystem::path& path);

} // namespace g0lab::io
