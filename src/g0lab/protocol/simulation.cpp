#include "g0lab/protocol/simulation.hpp"

#include "g0lab/core/parallel.hpp"
#include "g0lab/integrate/leapfrog.hpp"

#include <limits>
#include <stdexcept>

namespace g0lab {

Simulation::Simulation(Specimen& specimen, double skin, double time_step)
    : specimen_(specimen), list_(skin), dt_(time_step) {
  enable_flush_to_zero();
  specimen_.update_sphere_positions();
  list_.seed_history(specimen_.pair_history, specimen_.wall_history);
}

void Simulation::step(bool measure) {
  if (list_.needs_rebuild(specimen_))
    list_.build(specimen_);
  stats_ = forces_.compute(specimen_, list_, dt_, measure);
  advance_clumps(specimen_, dt_);
  drive_walls(specimen_.box, drives, servo, dt_);
  specimen_.time += dt_;
  ++specimen_.step;
}

double Simulation::unbalanced_ratio() const {
  if (!stats_.measured)
    throw std::logic_error("unbalanced_ratio() after a step that did not measure");
  const double mean_contact = stats_.mean_contact_force();
  if (mean_contact <= 0.0)
    return std::numeric_limits<double>::infinity();
  const auto& f = specimen_.clumps.force;
  const int n = static_cast<int>(f.size());
  return ordered_sum(n, [&](int c) { return f[c].norm(); }) / n / mean_contact;
}

void Simulation::store_history() {
  list_.export_history(specimen_.pair_history, specimen_.wall_history);
}

} // namespace g0lab
