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
  // A force on a clump of a later thread, and its torque, both to be subtracted there.
  struct Spill {
    int clump;
    Vec3 force, torque;
  };
  std::vector<std::vector<Spill>> spills_; // per thread, kept between steps (no allocation)
  // Per-thread sums of the wall measures and of |F|, added in thread order.
  std::vector<double> thread_wall_force_, thread_wall_stiffness_, thread_force_sum_;
  std::vector<int> thread_wall_contacts_;
};

} // namespace g0lab
