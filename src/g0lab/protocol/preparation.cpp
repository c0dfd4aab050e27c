#include "g0lab/protocol/preparation.hpp"

#include "g0lab/integrate/leapfrog.hpp"

namespace g0lab {

namespace {

EquilibriumCriteria equilibrium(const PreparationSettings& s, double pressure, double ratio) {
  return {pressure, ratio, s.stress_tolerance};
}

void add(PreparationResult& result, const StageResult& stage) {
  result.stages.push_back(stage);
  result.steps += stage.steps;
  result.wall_time += stage.wall_time;
}

void rest(Simulation& sim, const PreparationSettings& s, PreparationResult& result,
          const RowSink& sink) {
  if (s.rest_steps > 0)
    add(result,
        run_to_equilibrium(sim, "rest", equilibrium(s, s.confining_pressure, s.equilibrium_ratio),
                           s.limits, sink, s.rest_steps));
}

} // namespace

double preparation_time_step(const Specimen& specimen, const PreparationSettings& settings) {
  return settings.timestep_fraction * rayleigh_time_step(specimen);
}

PreparationResult prepare_specimen(Specimen& specimen, const PreparationSettings& settings,
                                   const RowSink& sink) {
  PreparationResult result;
  result.time_step = preparation_time_step(specimen, settings);
  const double p0 = settings.confining_pressure;
  const double p_lock =
      settings.rotation_lock_pressure > 0.0 ? settings.rotation_lock_pressure : p0;
  specimen.material.friction = settings.friction;
  specimen.rotation_locked = true;
  Simulation sim(specimen, settings.skin, result.time_step);
  sim.servo = settings.servo;
  sim.drives = servo_all(p_lock);
  add(result, run_to_equilibrium(sim, "compress-locked",
                                 equilibrium(settings, p_lock, settings.rotation_free_ratio),
                                 settings.limits, sink));
  specimen.rotation_locked = false;
  sim.drives = servo_all(p0);
  add(result,
      run_to_equilibrium(sim, "compress", equilibrium(settings, p0, settings.equilibrium_ratio),
                         settings.limits, sink));
  specimen.material.friction = settings.probe_friction;
  add(result, run_to_equilibrium(sim, "probe-friction",
                                 equilibrium(settings, p0, settings.equilibrium_ratio),
                                 settings.limits, sink));
  rest(sim, settings, result, sink);
  sim.store_history();
  return result;
}

PreparationResult recompress_specimen(Specimen& specimen, const PreparationSettings& settings,
                                      const RowSink& sink) {
  PreparationResult result;
  result.time_step = preparation_time_step(specimen, settings);
  specimen.material.friction = settings.probe_friction;
  specimen.rotation_locked = false;
  Simulation sim(specimen, settings.skin, result.time_step);
  sim.servo = settings.servo;
  sim.drives = servo_all(settings.confining_pressure);
  add(result, run_to_equilibrium(
                  sim, "recompress",
                  equilibrium(settings, settings.confining_pressure, settings.equilibrium_ratio),
                  settings.limits, sink));
  rest(sim, settings, result, sink);
  sim.store_history();
  return result;
}

} // namespace g0lab
