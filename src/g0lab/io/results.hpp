// Result files beside each specimen: history.csv, specimen.vtu (cell.vtu for a periodic one) and
// the JSON of the measures.
#pragma once

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/protocol/probe.hpp"
#include "g0lab/protocol/stage.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

namespace g0lab::io {

void write_history_csv(const std::vector<HistoryRow>& rows, const std::filesystem::path& path);
// Subspheres as VTK points (radius, clump id, clump long axis, orientation quaternion).
void write_vtu(const Specimen& specimen, const std::filesystem::path& path);
// A periodic cell as one VTK hexahedron, its corners origin + h s for s in {0, 1}^3, to draw with
// specimen.vtu (the walls, which take no part in a periodic specimen, are in neither file).
void write_cell_vtu(const PeriodicCell& cell, const std::filesystem::path& path);
nlohmann::json to_json(const StateMeasures& m);
nlohmann::json to_json(const Mat3& m);
// The histogram of |Ft| / (mu Fn), and per tolerance t of MobilisedFriction::tolerances the
// fractions "near_limit_<t>" of the contacts and "near_limit_kt_<t>" of their kt within t of 1.
nlohmann::json to_json(const MobilisedFriction& m);
// The same read back (the bin edges follow from MobilisedFriction::bins).
MobilisedFriction mobilised_friction_from_json(const nlohmann::json& j);
// "0.1pct", "1pct", "5pct": the key suffix of tolerance k.
std::string near_limit_suffix(std::size_t k);
// G0_MPa, nu0, G0_secant_MPa, nu0_secant of a fitted probe curve (dynamic or followed path).
nlohmann::json to_json(const LevelResult& fit);
// A stage of a preparation (name, steps, wall time, unbalanced ratio, method), and back.
nlohmann::json to_json(const StageResult& stage);
StageResult stage_result_from_json(const nlohmann::json& j);
// j[key] as a double, NaN where the file has null (what a NaN was written as).
double number_or_nan(const nlohmann::json& j, const char* key);
void write_json(const nlohmann::json& j, const std::filesystem::path& path);
nlohmann::json read_json(const std::filesystem::path& path);
// An object written with zlib's CRC-32 of its compact text under "crc32", for files that a run
// resumes from (a checkpoint's progress.json); the reader checks and removes it, and throws
// FileError naming the file when it is missing or does not match.
void write_checked_json(nlohmann::json j, const std::filesystem::path& path);
nlohmann::json read_checked_json(const std::filesystem::path& path);

// A string as one CSV field (RFC 4180): quoted, with each quote doubled, so that commas,
// quotes and line breaks in a series name keep the row's columns.
std::string csv_field(const std::string& text);

} // namespace g0lab::io
