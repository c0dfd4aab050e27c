#include "g0lab/study/study_status.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/results.hpp"

#include <fmt/format.h>

namespace g0lab::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<SpecimenState> all_states = {SpecimenState::finished, SpecimenState::measuring,
                                               SpecimenState::checkpointed, SpecimenState::failed,
                                               SpecimenState::not_started};

// "2 stages done (last: compress-locked), 41,000 steps into the next, 812 s in all".
std::string checkpoint_progress(const json& progress) {
  const json& stages = progress.value("finished_stages", json::array());
  const std::string last =
      stages.empty() ? std::string("none") : stages.back().value("stage", std::string("?"));
  return fmt::format("{} stage(s) done (last: {}), {} steps into the next, {:.0f} s in all",
                     stages.size(), last, progress.value("stage_steps", 0L),
                     progress.value("elapsed_s", 0.0));
}

} // namespace

std::string state_name(SpecimenState state) {
  switch (state) {
  case SpecimenState::finished:
    return "finished";
  case SpecimenState::measuring:
    return "measuring";
  case SpecimenState::checkpointed:
    return "checkpointed";
  case SpecimenState::failed:
    return "failed";
  case SpecimenState::not_started:
    break;
  }
  return "not started";
}

SpecimenStatus specimen_state(const fs::path& dir, const std::vector<std::string>& measurements) {
  SpecimenStatus s;
  s.id = dir.filename().string();
  if (fs::exists(dir / failed_file)) {
    s.state = SpecimenState::failed;
    try {
      s.detail = io::read_json(dir / failed_file).at("error").get<std::string>();
    } catch (const std::exception& e) {
      s.detail = fmt::format("(its {} cannot be read: {})", failed_file, e.what());
    }
    return s;
  }
  if (fs::exists(dir / "specimen") && fs::exists(dir / "summary.json")) {
    std::vector<std::string> missing;
    if (!fs::exists(dir / "analysis.json"))
      missing.push_back("analysis");
    for (const auto& m : measurements)
      if (!fs::exists(dir / (m == "probe" ? "probe.json" : "stiffness.json")))
        missing.push_back(m);
    s.state = missing.empty() ? SpecimenState::finished : SpecimenState::measuring;
    if (!missing.empty())
      s.detail = fmt::format("to do: {}", fmt::join(missing, ", "));
    return s;
  }
  if (fs::exists(dir / "checkpoint" / "progress.json")) {
    s.state = SpecimenState::checkpointed;
    try {
      s.detail = checkpoint_progress(io::read_json(dir / "checkpoint" / "progress.json"));
    } catch (const std::exception& e) {
      s.detail = fmt::format("(its progress.json cannot be read: {})", e.what());
    }
  }
  return s;
}

int StudyStatus::count(SpecimenState state) const {
  int n = 0;
  for (const auto& s : specimens)
    n += s.state == state;
  return n;
}

StudyStatus study_status(const fs::path& out) {
  const fs::path file = out / "plan.json";
  if (!fs::exists(file))
    throw FileError(fmt::format("{} does not exist: no study was run or submitted into {}",
                                file.string(), out.string()));
  const json plan = io::read_json(file);
  StudyStatus status;
  try {
    status.study = plan.at("study").get<std::string>();
    const json& chains = plan.at("chains");
    for (std::size_t c = 0; c < chains.size(); ++c)
      for (const json& specimen : chains[c]) {
        const std::string id = specimen.at("id").get<std::string>();
        SpecimenStatus s = specimen_state(
            out / "specimens" / id, specimen.at("measurements").get<std::vector<std::string>>());
        s.chain = static_cast<int>(c);
        status.specimens.push_back(s);
      }
  } catch (const json::exception& e) {
    throw FileError(fmt::format("{} is not a g0lab plan: {}", file.string(), e.what()));
  }
  return status;
}

json status_json(const StudyStatus& status) {
  json out = {{"study", status.study}, {"specimens", json::array()}};
  for (SpecimenState state : all_states)
    out["counts"][state_name(state)] = status.count(state);
  for (const auto& s : status.specimens)
    out["specimens"].push_back(
        {{"id", s.id}, {"chain", s.chain}, {"state", state_name(s.state)}, {"detail", s.detail}});
  return out;
}

std::string status_text(const StudyStatus& status) {
  std::string text =
      fmt::format("study '{}': {} specimens: ", status.study, status.specimens.size());
  std::vector<std::string> counts;
  for (SpecimenState state : all_states)
    counts.push_back(fmt::format("{} {}", status.count(state), state_name(state)));
  text += fmt::format("{}\n", fmt::join(counts, ", "));
  for (const auto& s : status.specimens)
    if (s.state != SpecimenState::finished)
      text += fmt::format("  chain {:3} {:12} {}{}\n", s.chain, state_name(s.state), s.id,
                          s.detail.empty() ? "" : ": " + s.detail);
  return text;
}

} // namespace g0lab::study
