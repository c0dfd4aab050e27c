#include "g0lab/protocol/simulation.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/integrate/leapfrog.hpp"
#include "g0lab/state/cell_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace g0lab {

Simulation::Simulation(Specimen& specimen, double skin, double time_step)
    : specimen_(specimen), list_(skin), dt_(time_step) {
  for (const auto& t : specimen_.templates)
    largest_size_ = std::max(largest_size_, t.bounding_radius);
  enable_flush_to_zero();
  specimen_.update_sphere_positions();
  list_.seed_history(specimen_.pair_history, specimen_.wall_history);
}

void Simulation::step(bool measure) {
  const int threads = thread_count();
  // A periodic specimen's clumps are wrapped into the cell on a schedule of their own, not at
  // every build: a wrap moves a clump by h n, which rounds, and the builds of a resumed run (its
  // first, and then those of the skin it adapts anew) fall on other steps than the uninterrupted
  // run's.
  const bool wrap = specimen_.cell && specimen_.step % wrap_interval_steps == 0;
  if (wrap)
    list_.wrap_into_cell(specimen_);
  if (specimen_.step % sort_interval_steps == 0)
    keep_in_cell_order(); // after the wrap: the bins of the clumps inside the cell
  if (wrap || list_.needs_rebuild(specimen_))
    list_.build(specimen_);
  if (step_rule_ && !relaxer && specimen_.step % StepRule::interval == 0)
    follow_present_contacts(); // the list was just brought up to date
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
  if (relaxer) {
    if (specimen_.cell)
      throw std::logic_error("FIRE does not relax a periodic cell");
    stats_ = forces_.compute(specimen_, list_, time_step(), measure);
    specimen_.time += relaxer->advance(specimen_, drives, servo, clump_shares_);
  } else {
    // Each thread integrates its own clumps as soon as their forces are summed.
    stats_ = forces_.compute(specimen_, list_, dt_, measure, [this](int first, int end) {
      advance_clump_range(specimen_, dt_, first, end);
    });
    if (specimen_.cell)
      drive_cell(specimen_, drives, cell_drive, servo, dt_, ContactForces::full_cell_interval);
    else
      drive_walls(specimen_.box, drives, servo, dt_);
    specimen_.time += dt_;
  }
  ++specimen_.step;
  // A blown-up value stays non-finite and a runaway clump stays out, so a check every 32 steps
  // (and on every measuring step, before anything is logged or saved from it) catches either
  // within 31 steps at a 32nd of the cost of a check per step.
  if (measure || specimen_.step % check_interval_steps == 0)
    check_state();
}

void Simulation::keep_in_cell_order() {
  const auto& walls = specimen_.box;
  const Vec3 origin = specimen_.cell ? specimen_.cell->origin
                                     : Vec3(walls.lower(0).position, walls.lower(1).position,
                                            walls.lower(2).position);
  const auto order = cell_order(specimen_.clumps.position, origin, 2.0 * largest_size_);
  if (std::is_sorted(order.begin(), order.end())) // in order: no renumbering, no build
    return;
  store_history();
  const auto new_sphere = specimen_.reorder_clumps(order);
  list_.follow_renumbering(specimen_.pair_history, specimen_.wall_history, new_sphere);
}

void Simulation::follow_modes(const StepRule& rule, double start_step) {
  step_rule_ = rule;
  dt_ = start_step > 0.0 ? start_step : rule.cap;
}

void Simulation::update_time_step() {
  // The build the next step would make from this same state.
  if (list_.needs_rebuild(specimen_))
    list_.build(specimen_);
  follow_present_contacts();
}

void Simulation::follow_present_contacts() {
  modes_ = mode_time_step(specimen_, touching_contacts(specimen_, list_));
  dt_ = step_rule_->next(dt_, modes_);
}

namespace {

const char* wall_name(int w) {
  static const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  return names[w];
}

// How far clump k lies beyond the active walls (0 inside), m.
double beyond_walls(const Specimen& s, int k) {
  double beyond = 0.0;
  for (const Wall& wall : s.box.walls)
    if (wall.active)
      beyond =
          std::max(beyond, wall.inward_sign() * (wall.position - s.clumps.position[k][wall.axis]));
  return beyond;
}

// The first quantity that has blown up, named for the user (see Simulation::check_state), or "".
std::string blow_up(const Specimen& s) {
  const auto& c = s.clumps;
  const std::pair<const char*, const std::vector<Vec3>*> vectors[] = {
      {"position", &c.position},
      {"velocity", &c.velocity},
      {"angular velocity", &c.angular_velocity},
      {"force", &c.force}};
  for (std::size_t k = 0; k < c.size(); ++k)
    for (const auto& [name, values] : vectors)
      if (!(*values)[k].allFinite())
        return fmt::format("clump {} has a non-finite {} ({}, {}, {})", c.id[k], name,
                           (*values)[k][0], (*values)[k][1], (*values)[k][2]);
  if (s.cell) {
    const PeriodicCell& cell = *s.cell;
    if (!cell.h.allFinite() || !cell.h_rate.allFinite() || !(cell.h.determinant() > 0.0))
      return fmt::format("the periodic cell has a non-finite or collapsed edge matrix (volume "
                         "{:.4g} m^3, rate norm {:.4g} m/s)",
                         cell.h.determinant(), cell.h_rate.norm());
    return {}; // the clumps are wrapped into the cell: none can escape
  }
  for (int w = 0; w < 6; ++w) {
    const Wall& wall = s.box.walls[w];
    if (!std::isfinite(wall.position) || !std::isfinite(wall.force))
      return fmt::format("wall {} has a non-finite position or force ({} m, {} N)", wall_name(w),
                         wall.position, wall.force);
  }
  for (int k = 0; k < static_cast<int>(c.size()); ++k)
    if (const double beyond = beyond_walls(s, k) / s.templates[c.template_id[k]].bounding_radius;
        beyond > 1.0)
      return fmt::format("clump {} at ({:.4g}, {:.4g}, {:.4g}) mm lies {:.3g} times its size "
                         "beyond the walls",
                         c.id[k], 1e3 * c.position[k][0], 1e3 * c.position[k][1],
                         1e3 * c.position[k][2], beyond);
  return {}; // nothing has: the sum overflowed, or a clump is within its own size of the walls
}

} // namespace

void Simulation::check_state() const {
  const auto& c = specimen_.clumps;
  const WallBox& box = specimen_.box;
  // One serial pass, no allocation: a sum of every value is finite only if each one is, and a
  // clump beyond the box by more than the largest size is counted (the message measures each
  // clump by its own size).
  double sum = 0.0;
  bool escaped = false;
  for (std::size_t k = 0; k < c.size(); ++k) {
    sum +=
        c.position[k].sum() + c.velocity[k].sum() + c.angular_velocity[k].sum() + c.force[k].sum();
    if (specimen_.cell)
      continue;
    for (int a = 0; a < 3; ++a)
      escaped |=
          (box.lower(a).active && c.position[k][a] < box.lower(a).position - largest_size_) ||
          (box.upper(a).active && c.position[k][a] > box.upper(a).position + largest_size_);
  }
  if (specimen_.cell) // a collapsed cell is as broken as an escaped clump
    escaped = !(specimen_.cell->h.determinant() > 0.0) || !specimen_.cell->h_rate.allFinite();
  else
    for (const Wall& wall : box.walls)
      sum += wall.position + wall.force;
  if (std::isfinite(sum) && !escaped)
    return;
  const std::string what = blow_up(specimen_);
  if (what.empty()) // beyond the largest size but within its own
    return;
  throw RunError(fmt::format(
      "by step {}: {}; the run is stopped and nothing is written from this state (a time step too "
      "large for the contacts, preparation.timestep_fraction, or a corrupted input file)",
      specimen_.step, what));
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
