// One time-stepping loop over a specimen: neighbour search, contact forces, clump integration
// and wall motion, in that order. Every protocol stage drives a Simulation.
#pragma once

#include "g0lab/boundary/cell_drive.hpp"
#include "g0lab/boundary/wall_drive.hpp"
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/integrate/fire.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/protocol/time_step.hpp"

#include <optional>

namespace g0lab {

class Simulation {
public:
  // Starts from the specimen's stored contact history.
  Simulation(Specimen& specimen, double skin, double time_step);

  // `measure` also sums the contact force magnitudes, which unbalanced_ratio() needs after it.
  void step(bool measure = false);
  // The last step measures.
  void run(std::int64_t steps) {
    for (std::int64_t k = 1; k <= steps; ++k)
      step(k == steps);
  }

  Specimen& specimen() { return specimen_; }
  const Specimen& specimen() const { return specimen_; }
  NeighborList& neighbors() { return list_; }
  const NeighborList& neighbors() const { return list_; }
  const ForceStats& stats() const { return stats_; }
  // The step length of the next step: the relaxer's while one is set.
  double time_step() const { return relaxer ? relaxer->time_step() : dt_; }
  // The leapfrog's step (what the next step takes without a relaxer).
  double leapfrog_time_step() const { return dt_; }

  // From now on the leapfrog's step follows the clumps' modes by `rule` (protocol/time_step.hpp):
  // it starts at `start_step` (rule.cap when 0) and is updated on every step of the specimen that
  // is a multiple of StepRule::interval and by update_time_step(). A run resumed from a
  // checkpoint passes the step it had and goes on bit for bit.
  void follow_modes(const StepRule& rule, double start_step = 0.0);
  bool follows_modes() const { return step_rule_.has_value(); }
  // Recomputes the mode limit of the present contacts and moves the step by the rule (at the start
  // of a stage, whose rotation lock or friction may differ from the last one's).
  void update_time_step();
  // The mode limit at the last update (infinite before any, or without contacts).
  const ModeTimeStep& modes() const { return modes_; }

  // Mean unbalanced force on the clumps over the mean contact force (infinite without contacts)
  // after a measuring step; throws std::logic_error after one that did not measure.
  double unbalanced_ratio() const;
  // Copies the live contact history into the specimen (before saving it).
  void store_history();

  // Throws RunError when the state has blown up: a non-finite position, velocity, angular
  // velocity or force of a clump, a non-finite wall position or force, or a clump more than its
  // size outside an active wall. A NaN spreads to every clump within a few steps, and nothing
  // computed from such a state means anything, so the run stops where it is found (step() checks
  // every check_interval_steps and on every measuring step).
  void check_state() const;
  // step() checks the state for a blow-up this often, and on every measuring step.
  static constexpr std::int64_t check_interval_steps = 32;
  // A periodic specimen's clumps are wrapped into the cell (with a build) on the steps that are
  // multiples of this; between wraps the list lists the images of clumps that left the cell.
  static constexpr std::int64_t wrap_interval_steps = 1000;
  // On the steps that are multiples of this the clumps are renumbered in cell order
  // (state/cell_order.hpp) where they have moved out of it, as LAMMPS sorts its atoms every 1000
  // steps: a pour's clumps fall out of the order they were generated in, and then each thread's
  // rows reach into the other's clumps (whose shares it must defer) and a large packing's
  // neighbours into other cache lines. On a schedule of the specimen's steps, so that a run
  // resumed from a checkpoint renumbers on the same steps as the uninterrupted run. A step may
  // thus renumber the specimen's clumps (its first step too): follow a clump by its id
  // (ClumpArrays::id), which messages and specimen.vtu name, not by its index.
  static constexpr std::int64_t sort_interval_steps = 1000;

  // The walls' drives; a periodic specimen's cell follows the same drives (drive_cell), its
  // shear rates from cell_drive.
  WallDrives drives;
  CellDrive cell_drive;
  ServoSettings servo;
  // While set, steps relax by FIRE instead of damped leapfrog and servo (frictionless stages).
  std::optional<FireRelaxer> relaxer;

private:
  // update_time_step() once the list is up to date.
  void follow_present_contacts();
  // Renumbers the clumps in cell order unless they are in it (see sort_interval_steps).
  void keep_in_cell_order();
  Specimen& specimen_;
  NeighborList list_;
  ContactForces forces_;
  ForceStats stats_;
  TeamShares clump_shares_; // of the list's current split and thread count
  int shares_version_ = -1;
  double dt_;
  std::optional<StepRule> step_rule_;
  ModeTimeStep modes_;
  double largest_size_ = 0.0; // the largest bounding radius of the specimen's templates
};

} // namespace g0lab
