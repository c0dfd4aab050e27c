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
  const int threads = thread_count();
  if (list_.needs_rebuild(specimen_))
    list_.build(specimen_);
  // The integrator takes the clumps of each thread's force rows (see TeamShares).
  if (static_cast<int>(clump_shares_.bounds.size()) != threads + 1 ||
      shares_version_ != list_.split_version()) {
    shares_version_ = list_.split_version();
    clump_shares_.bounds.resize(threads + 1);
    for (int t = 0; t <= threads; ++t)
      clump_shares_.bounds[t] =
          t < threads ? list_.thread_clumps(t, threads).first : specimen_.clumps.size();
  }
  // The tangential history advances over the last move, made with the step length it had.
  stats_ = forces_.compute(specimen_, list_, time_step(), measure);
  if (relaxer) {
    specimen_.time += relaxer->advance(specimen_, drives, servo, clump_shares_);
  } else {
    advance_clumps(specimen_, dt_, clump_shares_);
    drive_walls(specimen_.box, drives, servo, dt_);
    specimen_.time += dt_;
  }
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
