// Evaluates every contact of a step: subsphere pairs and subsphere-wall pairs. Writes the net
// force and torque of each clump and the measured force and stiffness of each wall.
#pragma once

#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/state/specimen.hpp"

#include <array>
#include <functional>
#include <vector>

namespace g0lab {

namespace contact {
struct PairBatch; // contact/pair_batch.hpp
struct PairLaw;
} // namespace contact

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
  // `then_own_clumps(first, end)`, if given, runs on each thread for the clumps it owns as soon
  // as their forces are complete, in the same parallel region (the integrator: one fork and
  // join per step, and the split balances the threads' forces and integration together).
  using OwnClumpPass = std::function<void(int first_clump, int end_clump)>;
  ForceStats compute(Specimen& specimen, NeighborList& list, double dt, bool measure = true,
                     const OwnClumpPass& then_own_clumps = {});

  // The terms of a periodic cell's stress and stiffness: the contacts' moments sum l_k F_k
  // (k = x, y, z), their symmetric shear parts (xy, yz, zx), and the servo stiffness sum
  // kn (n_k l_k)^2 (contact::PairBatch::cell_stiffness).
  static constexpr int cell_terms = 9;
  using CellSums = std::array<double, cell_terms>;
  // A periodic cell's whole stress (its shears too) is summed on the steps that are multiples
  // of this, and on measuring steps (full_cell_step).
  static constexpr int full_cell_interval = 10;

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
  // Where one thread's contact forces go (see compute): straight to its own clumps from
  // direct_from on, deferred otherwise; |F| to the clump of the row (or of the wall's subsphere),
  // which only its owner touches, when measuring.
  struct ThreadShares {
    Vec3 *force, *torque;
    int direct_from, end_clump;
    std::vector<DeferredShare>* deferred;
    double* magnitude; // null: not measuring
    // Periodic only (else null): per term t (cell_terms) an array over the clumps of each one's
    // share, which only the owner of the clump's rows writes and finish_step adds up. The
    // moments of the pairs come by the virial's decomposition: with l = x_b + s - x_a for a pair
    // of clump a and the image of b shifted by s, sum l F = sum over the pairs across the faces
    // of s F (add_crossing, with the pairs) - sum over the clumps of x F_pairs (their force from
    // the pairs, subtract_positions_times_forces, once a clump's force is complete), so that a
    // pair inside the cell adds nothing. `full_cell` (full_cell_step): all 9 terms, else the 3
    // normal moments that the servo reads at every step.
    double* const* cell_sums;
    bool full_cell;
    void add(int c, const Vec3& f, const Vec3& moment) const {
      if (c >= direct_from && c < end_clump) {
        force[c] += f;
        torque[c] += moment;
      } else {
        deferred->push_back({c, f, moment});
      }
    }
    void add_magnitude(int a, const Vec3& f) const {
      if (magnitude)
        magnitude[a] += f.norm();
    }
    // A pair of clump a across the cell's faces: its image's shift s times its force F on a.
    void add_crossing(int a, const Vec3& s, const Vec3& f) const {
      for (int k = 0; k < 3; ++k)
        cell_sums[k][a] += s[k] * f[k];
      if (!full_cell)
        return;
      cell_sums[3][a] += 0.5 * (s[0] * f[1] + s[1] * f[0]);
      cell_sums[4][a] += 0.5 * (s[1] * f[2] + s[2] * f[1]);
      cell_sums[5][a] += 0.5 * (s[2] * f[0] + s[0] * f[2]);
    }
    void add_cell_stiffness(int a, const Vec3& stiffness) const {
      for (int k = 0; k < 3; ++k)
        cell_sums[6 + k][a] += stiffness[k];
    }
  };
  struct BatchCounts {
    int touching = 0, sliding = 0;
  };
  // The forces of a resolved batch to the clumps (and each entry's new shear), the rare pair
  // with a large twist by the scalar law; periodic, their shares of the cell's sums
  // (ThreadShares::cell_sums; `full_cell`: the stiffness too, which resolve computed).
  template <bool periodic, bool full_cell>
  BatchCounts add_batch_forces(const Specimen& specimen, NeighborList& list,
                               const contact::PairBatch& batch, const contact::PairLaw& law,
                               const ThreadShares& shares);
  // The scalar law on subsphere pair (i, j) of list entry e, for the rare pair whose twist is
  // beyond the batch's series (contact/pair_batch.hpp); returns whether it slides.
  bool add_scalar_pair(const Specimen& specimen, NeighborList& list, int i, int j, int e,
                       const contact::PairLaw& law, const ThreadShares& shares);
  // The sphere-wall contacts of rows [first_row, last_row): Hertz normal force, Mindlin shear
  // with the wall friction, each wall entry's force and stiffness for finish_step.
  void add_wall_forces(const Specimen& specimen, NeighborList& list, int first_row, int last_row,
                       const contact::PairLaw& law, const ThreadShares& shares);
  // Periodic: the clumps' part of the cell's moments, -(x - origin) F_pairs of the clumps
  // [first_clump, end_clump), whose forces are complete (ThreadShares::cell_sums).
  void subtract_positions_times_forces(const Specimen& specimen, int first_clump, int end_clump,
                                       bool full);
  // Gravity and no torque on the clumps [first_clump, end_clump) a thread owns (and no measured
  // sum); returns the first of them that no row before first_row touches.
  int reset_owned_clumps(Specimen& specimen, const NeighborList& list, int first_row,
                         int first_clump, int end_clump, bool measure);
  // After the threads: the walls' forces and stiffnesses in entry order (a periodic cell's
  // stress and stiffness in clump order), the step's statistics, and every rebalance_interval
  // steps a new split of the rows.
  ForceStats finish_step(Specimen& specimen, NeighborList& list, int contacts, int sliding,
                         bool measure);

  // A periodic specimen's cell stress and servo stiffness from the clumps' sums (finish_step):
  // at every step its normal stresses, on a full step (full_cell_step) the whole tensor with the
  // dynamic term and the stiffness, which hold until the next full step.
  void measure_cell(Specimen& specimen, bool full) const;
  // Steps that measure, and every full_cell_interval-th step of the specimen, sum every cell
  // term: the shear stresses, the dynamic term and the servo's stiffness change slowly next to
  // the normal stresses that the servo drives, and the other steps sum three terms of nine.
  static bool full_cell_step(const Specimen& specimen, bool measure) {
    return measure || specimen.step % full_cell_interval == 0;
  }

  static constexpr int rebalance_interval = 100;     // steps between splits of the rows
  std::vector<std::vector<DeferredShare>> deferred_; // per thread, kept (no allocation per step)
  std::vector<WallMeasure> walls_;                   // per wall-list entry
  std::vector<double> clump_force_sum_;              // sum of |F| of each clump's rows and walls
  std::array<std::vector<double>, cell_terms> cell_sums_; // periodic: ThreadShares::cell_sums
  std::array<double*, cell_terms> cell_sum_arrays_{};     // their data()
  std::vector<double> busy_seconds_; // per thread, since the last split (waits excluded)
  // Periodic: per image code, the shift h n and its velocity h_rate n, set at each call.
  std::array<Vec3, PeriodicCell::images> image_shift_{};
  std::array<Vec3, PeriodicCell::images> image_velocity_{};
  int timed_calls_ = 0;
};

} // namespace g0lab
