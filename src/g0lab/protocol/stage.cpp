#include "g0lab/protocol/stage.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/stop_request.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace g0lab {

bool criteria_met(const Simulation& sim, const EquilibriumCriteria& criteria, double ratio) {
  if (!(ratio < criteria.max_ratio))
    return false;
  const Specimen& s = sim.specimen();
  const auto within = [&](double stress) {
    return std::abs(stress - criteria.target_stress) <=
           criteria.stress_tolerance * criteria.target_stress;
  };
  if (s.cell) {
    for (int a = 0; a < 3; ++a)
      if (!within(s.boundary_stress(a)))
        return false;
    // Its shear stresses, where the cell controls them, within the same tolerance of zero.
    if (s.cell->shear_stress_control)
      for (auto [a, b] : {std::pair{1, 2}, {0, 2}, {0, 1}})
        if (std::abs(s.cell->stress(a, b)) > criteria.stress_tolerance * criteria.target_stress)
          return false;
    return true;
  }
  for (const Wall& wall : s.box.walls)
    if (!within(wall.force / s.box.area(wall.axis)))
      return false;
  return true;
}

HistoryRow history_row(const Simulation& sim, const std::string& stage, double ratio) {
  const Specimen& s = sim.specimen();
  HistoryRow row;
  row.stage = stage;
  row.step = s.step;
  row.time = s.time;
  for (int a = 0; a < 3; ++a)
    row.wall_stress[a] = s.boundary_stress(a);
  row.void_ratio = s.void_ratio();
  row.unbalanced_ratio = ratio;
  row.cn_sphere = 2.0 * sim.stats().contacts / static_cast<double>(s.clumps.size());
  row.time_step = sim.time_step();
  return row;
}

StageResult run_to_equilibrium(Simulation& sim, const std::string& name,
                               const EquilibriumCriteria& criteria, const StageLimits& limits,
                               const RowSink& sink, std::int64_t min_steps,
                               const StageCheckpoint& checkpoint) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto wall_time = [&] {
    return checkpoint.wall_time + std::chrono::duration<double>(clock::now() - start).count();
  };
  auto last_log = start;
  std::int64_t last_log_step = checkpoint.steps_done;
  bool save_due = false;
  StageResult result{name};
  for (std::int64_t k = checkpoint.steps_done + 1;; ++k) {
    if (save_due && sim.neighbors().needs_rebuild(sim.specimen())) {
      sim.check_state(); // a checkpoint is never saved from a blown-up state
      checkpoint.save(k - 1, wall_time());
      save_due = false;
      if (const int signal = stop_signal())
        throw StopRequested(signal, fmt::format("saved a checkpoint at step {} of stage '{}'; run "
                                                "the same command again to resume",
                                                sim.specimen().step, name));
    }
    const bool check = k % limits.check_interval == 0;
    const bool log = k % limits.log_interval == 0;
    sim.step(check || log);
    if (!check && !log)
      continue;
    if (check && checkpoint.due && !save_due)
      save_due = checkpoint.due();
    // A stop request: save at the next step, which rebuilds the list, and stop there.
    if (check && stop_signal()) {
      if (!checkpoint.save)
        throw StopRequested(stop_signal(), fmt::format("stage '{}' saved nothing", name));
      save_due = true;
      sim.neighbors().request_rebuild();
    }
    const double ratio = sim.unbalanced_ratio();
    const bool done = check && k >= min_steps && criteria_met(sim, criteria, ratio);
    if (log || done) {
      const auto now = clock::now();
      HistoryRow row = history_row(sim, name, ratio);
      row.steps_per_second =
          (k - last_log_step) / std::chrono::duration<double>(now - last_log).count();
      last_log = now;
      last_log_step = k;
      if (sink)
        sink(row);
    }
    if (done) {
      result.steps = k;
      result.unbalanced_ratio = ratio;
      result.wall_time = wall_time();
      return result;
    }
    if (k >= limits.max_steps)
      throw RunError(fmt::format(
          "stage '{}' did not reach equilibrium in {} steps (unbalanced ratio {:.3g}, target "
          "{:.3g}; wall stresses {:.1f}, {:.1f}, {:.1f} kPa, target {:.1f} kPa); raise "
          "preparation.max_steps or relax the criteria",
          name, k, ratio, criteria.max_ratio, sim.specimen().boundary_stress(0) / 1e3,
          sim.specimen().boundary_stress(1) / 1e3, sim.specimen().boundary_stress(2) / 1e3,
          criteria.target_stress / 1e3));
  }
}

} // namespace g0lab
