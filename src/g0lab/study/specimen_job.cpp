#include "g0lab/study/specimen_job.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/atomic_file.hpp"
#include "g0lab/io/preparation_file.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"

#include <chrono>
#include <limits>
#include <optional>

#include <fmt/format.h>

namespace g0lab::study {

namespace {

namespace fs = std::filesystem;

nlohmann::json to_json(const HistoryRow& r) {
  return {{"stage", r.stage},
          {"step", r.step},
          {"time", r.time},
          {"wall_stress", r.wall_stress},
          {"void_ratio", r.void_ratio},
          {"unbalanced_ratio", r.unbalanced_ratio},
          {"cn_sphere", r.cn_sphere},
          {"time_step", r.time_step},
          {"steps_per_second", r.steps_per_second}};
}

// JSON has no infinity (the unbalanced ratio before the first contact): it is written as null.
double number_or_infinity(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>();
}

HistoryRow history_row_from(const nlohmann::json& j) {
  HistoryRow r;
  r.stage = j.at("stage").get<std::string>();
  r.step = j.at("step").get<std::int64_t>();
  r.time = j.at("time").get<double>();
  for (int a = 0; a < 3; ++a)
    r.wall_stress[a] = number_or_infinity(j.at("wall_stress").at(a));
  r.void_ratio = number_or_infinity(j.at("void_ratio"));
  r.unbalanced_ratio = number_or_infinity(j.at("unbalanced_ratio"));
  r.cn_sphere = number_or_infinity(j.at("cn_sphere"));
  r.time_step = j.at("time_step").get<double>();
  r.steps_per_second = number_or_infinity(j.at("steps_per_second"));
  return r;
}

// A preparation in progress, saved in DIR/checkpoint: the specimen in a state file named by its
// step, and progress.json, which names that file. progress.json is written last and atomically,
// so a kill at any moment leaves the previous checkpoint or the new one, never half of one.
struct Checkpoint {
  Specimen specimen;
  PreparationProgress progress;
  std::vector<HistoryRow> rows;
  double elapsed_s = 0.0; // wall time of the preparation before the save, generation included
  int resumes = 0;
};

fs::path checkpoint_folder(const fs::path& dir) {
  return dir / "checkpoint";
}

// The checkpoint belongs to the same input and starting specimen, or it is not used.
nlohmann::json checkpoint_key(const io::PrepareInput& input, const fs::path& continue_from) {
  return {{"input", io::to_json(input)}, {"continued_from", continue_from.filename().string()}};
}

void save_checkpoint(const fs::path& dir, const nlohmann::json& key, const Checkpoint& c) {
  const fs::path folder = checkpoint_folder(dir);
  fs::create_directories(folder);
  const std::string state = fmt::format("state-{}", c.specimen.step);
  io::save_specimen(c.specimen, folder / state);
  nlohmann::json j = key;
  j["state"] = state;
  j["finished_stages"] = nlohmann::json::array();
  for (const auto& st : c.progress.finished)
    j["finished_stages"].push_back(io::to_json(st));
  j["stage_steps"] = c.progress.steps;
  j["stage_wall_time_s"] = c.progress.wall_time;
  j["stage_time_step_s"] = c.progress.time_step;
  const FireState& f = c.progress.fire;
  j["stage_fire"] = {{"time_step_s", f.time_step},
                     {"alpha", f.alpha},
                     {"steps", f.steps},
                     {"positive_steps", f.positive_steps},
                     {"restarts", f.restarts}};
  j["elapsed_s"] = c.elapsed_s;
  j["resumes"] = c.resumes;
  j["history"] = nlohmann::json::array();
  for (const auto& r : c.rows)
    j["history"].push_back(to_json(r));
  io::write_checked_json(j, folder / "progress.json");
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().filename().string().starts_with("state-") && entry.path().filename() != state)
      fs::remove(entry.path());
}

// A checkpoint that cannot be read or fails its checksum (a bit flipped on disk, a file removed
// by hand, another version's) is set aside as DIR/checkpoint.corrupt, for a look, with a warning,
// and the preparation starts again: it costs time, never a wrong answer.
std::optional<Checkpoint> load_checkpoint(const fs::path& dir, const nlohmann::json& key,
                                          Reporter& reporter) try {
  const fs::path file = checkpoint_folder(dir) / "progress.json";
  if (!fs::exists(file))
    return std::nullopt;
  const nlohmann::json j = io::read_checked_json(file);
  if (j.value("input", nlohmann::json{}) != key["input"] ||
      j.value("continued_from", std::string{}) != key["continued_from"])
    return std::nullopt;
  Checkpoint c;
  c.specimen = io::load_specimen(checkpoint_folder(dir) / j.at("state").get<std::string>());
  for (const auto& st : j.at("finished_stages"))
    c.progress.finished.push_back(io::stage_result_from_json(st));
  c.progress.steps = j.at("stage_steps");
  c.progress.wall_time = j.at("stage_wall_time_s");
  c.progress.time_step = j.at("stage_time_step_s");
  const nlohmann::json& f = j.at("stage_fire");
  c.progress.fire = {f.at("time_step_s"), f.at("alpha"), f.at("steps"), f.at("positive_steps"),
                     f.at("restarts")};
  c.elapsed_s = j.at("elapsed_s");
  c.resumes = j.at("resumes").get<int>() + 1;
  for (const auto& r : j.at("history"))
    c.rows.push_back(history_row_from(r));
  return c;
} catch (const std::exception& e) {
  const fs::path aside = dir / "checkpoint.corrupt";
  std::error_code ignored;
  fs::remove_all(aside, ignored);
  fs::rename(checkpoint_folder(dir), aside, ignored);
  reporter.warning(fmt::format("the checkpoint in {} cannot be used ({}); it is set aside as {} "
                               "and the preparation starts from the beginning",
                               checkpoint_folder(dir).string(), e.what(), aside.string()));
  return std::nullopt;
}

// The files that a preparation and the measurements of its specimen write into DIR (the
// specimen file first: without it the folder counts as unfinished), and no others.
void remove_results(const fs::path& dir) {
  if (!fs::is_directory(dir))
    return;
  for (const char* name : {"specimen", "summary.json", "input.json", "history.csv", "specimen.vtu",
                           "cell.vtu", "probe_start", "analysis.json"})
    fs::remove(dir / name);
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if ((name.starts_with("probe") && (name.ends_with(".json") || name.ends_with(".csv"))) ||
        name.starts_with("stiffness"))
      fs::remove(entry.path());
  }
}

} // namespace

PreparationReport prepare_to_directory(const io::PrepareInput& input, const fs::path& dir,
                                       const std::string& label, Reporter& reporter,
                                       const fs::path& continue_from,
                                       double checkpoint_interval_s) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  io::prepare_output_folder(dir); // before any work, not at the first checkpoint
  const nlohmann::json key = checkpoint_key(input, continue_from);
  Checkpoint c;
  bool resumed = false;
  if (auto saved = load_checkpoint(dir, key, reporter)) {
    c = std::move(*saved);
    resumed = true;
  }
  const double elapsed_before = c.elapsed_s;
  remove_results(dir); // of whatever specimen was here before: none may outlive it
  const auto sink = [&](const HistoryRow& row) {
    c.rows.push_back(row);
    reporter.stage_row(label, row);
  };
  Specimen& s = c.specimen;
  PreparationCheckpoints checkpoints;
  checkpoints.interval_s = checkpoint_interval_s;
  // The specimen saved is c.specimen, the one being prepared.
  checkpoints.save = [&](const Specimen&, const PreparationProgress& p) {
    c.progress = p;
    c.elapsed_s = elapsed_before + elapsed();
    save_checkpoint(dir, key, c);
  };
  if (!resumed) {
    if (continue_from.empty()) {
      s.material = input.material;
      s.templates.push_back(io::make_template(input.specimen));
      generate_specimen(s, input.specimen.generation);
    } else {
      s = io::load_specimen(continue_from / "specimen");
    }
  }
  const PreparationProgress resume = c.progress;
  const PreparationResult result =
      continue_from.empty() ? prepare_specimen(s, input.preparation, sink, checkpoints, resume)
                            : recompress_specimen(s, input.preparation, sink, checkpoints, resume);
  reporter.task_done(label);
  PreparationReport report;
  report.state = measure_specimen(s, input.preparation.skin);
  report.clumps = s.clumps.size();
  report.subspheres = s.spheres.size();
  report.aspect_ratio = s.templates.at(0).aspect_ratio;
  report.template_name = s.templates.at(0).name;
  report.friction_prep = input.preparation.friction;
  report.friction = s.material.friction;
  report.confining_pressure = input.preparation.confining_pressure;
  report.seed = input.specimen.generation.seed;
  report.deposition_angle = input.specimen.generation.deposition_angle;
  report.threads = thread_count();
  report.method = input.preparation.method;
  report.result = result;
  report.wall_time_s = elapsed_before + elapsed();
  if (!continue_from.empty())
    report.continued_from = continue_from.filename().string();
  if (resumed)
    report.resumes = c.resumes;
  // The specimen file last: its presence marks the folder as finished.
  io::write_json(io::to_json(input), dir / "input.json");
  io::write_history_csv(c.rows, dir / "history.csv");
  io::write_vtu(s, dir / "specimen.vtu");
  if (s.cell)
    io::write_cell_vtu(*s.cell, dir / "cell.vtu");
  io::write_json(io::to_json(report), dir / "summary.json");
  io::save_specimen(s, dir / "specimen");
  fs::remove_all(checkpoint_folder(dir));
  return report;
}

} // namespace g0lab::study
