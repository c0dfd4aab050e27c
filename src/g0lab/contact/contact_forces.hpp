// Evaluates every contact of a step: subsphere pairs and subsphere-wall pairs. Writes the net
// force and torque of each clump and the measured force and stiffness of each wall.
#pragma once

#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/state/specimen.hpp"

#include <vector>

namespace g0lab {

struct ForceStats {
  int contacts = 0; // touching subsphere pairs
  int sliding = 0;  // of which at the Coulomb cap
  int wall_contacts = 0;
  bool measured = false;        // contact_force_sum was accumulated (it costs a sqrt per contact)
  double contact_force_sum = 0; // sum of |F| over all touching pairs, walls included
  double mean_contact_force() const {
    const int all = contacts + wall_contacts;
    return all > 0 ? contact_force_sum / all : 0.0;
  }
};

class ContactForces {
public:
  // Advances the tangential history by one step of length dt using the leapfrog velocities
  // (the motion over the last step), then accumulates forces, torques and gravity. `measure`
  // also sums |F| for the mean contact force (the unbalanced ratio needs it only now and then).
  ForceStats compute(Specimen& specimen, NeighborList& list, double dt, bool measure = true);

private:
  // A force (and torque) to add to a clump after the loops, in the order it was found.
  struct DeferredShare {
    int clump;
    Vec3 force, torque;
  };
  struct WallMeasure {
    double normal_force = 0.0, stiffness = 0.0;
    bool touching = false;
  };
  static constexpr int rebalance_interval = 100;     // steps between splits of the rows
  std::vector<std::vector<DeferredShare>> deferred_; // per thread, kept (no allocation per step)
  std::vector<WallMeasure> walls_;                   // per wall-list entry
  std::vector<double> clump_force_sum_;              // sum of |F| of each clump's rows and walls
  std::vector<double> busy_seconds_;                 // per thread, since the last split
  int timed_calls_ = 0;
};

} // namespace g0lab
