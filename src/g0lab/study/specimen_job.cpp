#include "g0lab/study/specimen_job.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"

#include <chrono>

namespace g0lab::study {

nlohmann::json specimen_summary(const Specimen& specimen, const io::PrepareInput& input) {
  const auto m = measure_specimen(specimen, input.preparation.skin);
  nlohmann::json j = io::to_json(m);
  j["clumps"] = specimen.clumps.size();
  j["subspheres"] = specimen.spheres.size();
  j["aspect_ratio"] = specimen.templates.at(0).aspect_ratio;
  j["template"] = specimen.templates.at(0).name;
  j["friction_prep"] = input.preparation.friction;
  j["friction"] = specimen.material.friction;
  j["p0_kPa"] = input.preparation.confining_pressure / 1e3;
  j["seed"] = input.specimen.generation.seed;
  j["orientation"] = input.specimen.generation.deposition_angle ? "deposition" : "random";
  if (input.specimen.generation.deposition_angle)
    j["deposition_angle_deg"] = *input.specimen.generation.deposition_angle * 180.0 / pi;
  j["threads"] = thread_count();
  return j;
}

nlohmann::json prepare_to_directory(const io::PrepareInput& input, const std::filesystem::path& dir,
                                    const std::string& label,
                                    const std::filesystem::path& continue_from) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<HistoryRow> rows;
  const io::ProgressDisplay progress(label);
  const auto sink = [&](const HistoryRow& row) {
    rows.push_back(row);
    progress(row);
  };
  Specimen s;
  PreparationResult result;
  if (continue_from.empty()) {
    s.material = input.material;
    s.templates.push_back(io::make_template(input.specimen));
    generate_specimen(s, input.specimen.generation);
    result = prepare_specimen(s, input.preparation, sink);
  } else {
    s = io::load_specimen(continue_from / "specimen");
    result = recompress_specimen(s, input.preparation, sink);
  }
  progress.done();
  nlohmann::json summary = specimen_summary(s, input);
  summary["steps"] = result.steps;
  summary["time_step_s"] = result.time_step;
  summary["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary["unbalanced_ratio"] = result.stages.back().unbalanced_ratio;
  if (!continue_from.empty())
    summary["continued_from"] = continue_from.filename().string();
  for (const auto& st : result.stages)
    summary["stages"].push_back({{"name", st.name},
                                 {"steps", st.steps},
                                 {"wall_time_s", st.wall_time},
                                 {"unbalanced_ratio", st.unbalanced_ratio}});
  // The specimen file last: its presence marks the folder as finished.
  io::write_json(io::to_json(input), dir / "input.json");
  io::write_history_csv(rows, dir / "history.csv");
  io::write_vtu(s, dir / "specimen.vtu");
  io::write_json(summary, dir / "summary.json");
  io::save_specimen(s, dir / "specimen");
  return summary;
}

} // namespace g0lab::study
