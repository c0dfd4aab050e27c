// analysis.json, probe.json and probe.csv: the microstructure of a specimen and its dynamic probe
// (AnalysisReport, ProbeReport), and what a study reads back from them. The one place that names
// their keys.
#pragma once

#include "g0lab/report/analysis_report.hpp"
#include "g0lab/report/probe_report.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace g0lab::io {

// The state measures (io/results.hpp), "orientation_histogram" (bin edges in degrees and counts)
// and, with friction, "mobilised_friction".
nlohmann::json to_json(const Microstructure& m);
nlohmann::json to_json(const OrientationHistogram& h);
// analysis.json: the microstructure as prepared, "clumps", "subspheres".
nlohmann::json to_json(const AnalysisReport& a);
// probe.json: the last level's "G0_MPa", "nu0" (and "_secant"), every level, the probe's
// settings and record (drift, sliding, steps), "microstructure" as prepared and
// "microstructure_start" (with "mobilised_friction_start") of the held state, "conditioning"
// and "rate_check" where run.
nlohmann::json to_json(const ProbeReport& p);

// probe.csv: the probe curve, a row per record_interval steps (strains, wall stresses in kPa,
// gamma, the sliding share and the unbalanced ratio).
// `shear`: a simple-shear probe, whose rows end in its shear stress.
void write_probe_csv(const ProbeResult& result, const std::filesystem::path& path,
                     bool shear = false);

// What a study reads back from analysis.json.
struct StoredAnalysis {
  nlohmann::json orientation_histogram; // as to_json(OrientationHistogram) wrote it
  std::optional<MobilisedFriction> friction;
};
StoredAnalysis read_analysis_file(const std::filesystem::path& path);

// What a study reads back from probe.json (of this version or an older one).
struct StoredProbe {
  double strain_rate = 0.0;
  // The levels asked for; files that predate their record give the fitted levels' gammas.
  std::vector<double> gamma_levels;
  bool gamma_levels_recorded = false;
  ProbeConditioning conditioning; // unload_fraction = rest_friction = 0 where none ran
  bool conditioned = false;
  std::optional<double> rate_change;                   // of the rate check
  double g0_mpa = 0.0, nu0 = 0.0, g0_secant_mpa = 0.0; // NaN where the file has null
  double sliding_fraction = 0.0;
  bool small_strain = true;
  double linearity_deviation = 0.0; // |secant / least-squares G0 - 1|
  int drift_holds = 1;
  double drift_rate = 0.0;        // 1/s, the largest over the axes at the last hold
  bool crept = false;             // still creeping after max_holds
  double creep_uncertainty = 0.0; // relative, of the probe's G0 (ProbeResult::creep_uncertainty)
  double wall_time_s = 0.0;
  // The held state the probe started from.
  std::optional<double> e0_start, cn_particle_start, cn_sphere_start;
  std::optional<MobilisedFriction> friction_start;
};
StoredProbe read_probe_file(const std::filesystem::path& path);

} // namespace g0lab::io
