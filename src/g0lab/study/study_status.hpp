// Where a study's specimens stand, read from its result folder alone (plan.json and the specimen
// folders), so that it reads the same for a local run, a killed one, or cluster tasks that are
// still running: `g0lab status DIR`.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace g0lab::study {

// In a specimen folder: the message of the run that failed on it. Removed when a run starts it
// again.
inline constexpr const char* failed_file = "failed.json";

enum class SpecimenState {
  finished,     // prepared, analysed and every measurement of the plan written
  measuring,    // prepared; a measurement is still to come
  checkpointed, // a preparation in progress, saved
  failed,       // the last run of it failed (failed.json)
  not_started
};

std::string state_name(SpecimenState state);

struct SpecimenStatus {
  std::string id;
  int chain = 0;
  SpecimenState state = SpecimenState::not_started;
  std::string detail; // the failure's message, or the checkpoint's progress
};

SpecimenStatus specimen_state(const std::filesystem::path& dir,
                              const std::vector<std::string>& measurements);

struct StudyStatus {
  std::string study;
  std::vector<SpecimenStatus> specimens; // in the plan's chain order
  int count(SpecimenState state) const;
};

// Throws FileError naming the file when DIR has no plan.json (no study was run or submitted
// there).
StudyStatus study_status(const std::filesystem::path& out);

nlohmann::json status_json(const StudyStatus& status);
std::string status_text(const StudyStatus& status);

} // namespace g0lab::study
