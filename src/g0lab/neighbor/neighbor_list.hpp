// Verlet lists with a skin for subsphere pairs and subsphere-wall pairs, built on a cell grid,
// with the tangential contact history stored flat beside each entry and carried over rebuilds.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace g0lab {

class NeighborList {
public:
  explicit NeighborList(double skin) : skin_(skin), max_skin_(skin) {}

  // From the next build on, each build chooses the skin that makes a step cheapest at the
  // pace of the interval just ended: a thicker skin lists more pairs beyond the touching ones
  // (a distance test each, every step), a thinner one rebuilds sooner (see build()). The skin
  // stays between 1/20 of the skin given at construction and that skin. Results do not depend
  // on it: only touching pairs carry force or history, and the rebuild test keeps every pair
  // that may touch listed.
  void adapt_skin() { adaptive_ = true; }
  double skin() const { return skin_; }
  // Every subsphere had the same radius at the last build (every protocol specimen): a pair's
  // reach is then twice the row's radius, one load fewer per listed pair.
  bool equal_radii() const { return equal_radii_; }
  // And every subsphere is its clump's only, centred sphere (a sphere packing): its arm is zero.
  bool sphere_packing() const { return sphere_packing_; }
  // True once a subsphere or wall may have moved far enough for a contact to be missed.
  bool needs_rebuild(const Specimen& specimen) const;
  // The next needs_rebuild() says yes (a checkpoint on a stop request: see protocol/stage).
  void request_rebuild() { force_rebuild_ = true; }
  // Periodic specimens: moves each clump whose centre lies outside the cell back in by a
  // lattice vector h n (its subspheres with it), as LAMMPS remaps at reneighbouring; nothing for
  // a walled one. The caller runs it just before build(), so that positions are continuous
  // between builds (the list's image codes hold until the next build).
  void wrap_into_cell(Specimen& specimen);
  // Rebuilds both lists from the current positions, keeping the history of surviving entries.
  // Periodic: pairs across the cell's faces are listed with the image of j they pair with; a
  // RunError if the cell is under 3 cutoffs wide, or a clump so far outside it (not wrapped)
  // that an image beyond n in {-1, 0, 1}^3 would be needed.
  void build(const Specimen& specimen);
  // Starts the history from a stored copy; the next build() picks it up.
  void seed_history(const PairHistory& pairs, const WallHistory& walls);
  // After Specimen::reorder_clumps: the history in the new numbering (the specimen's copy, which
  // the reorder renumbered) for the next build(), which needs_rebuild() asks for, and each
  // subsphere's place at the last build under its new index (`new_sphere`, the reorder's
  // result), so that the skin goes on adapting to the motion.
  void follow_renumbering(const PairHistory& pairs, const WallHistory& walls,
                          const std::vector<int>& new_sphere);
  // Flat copy of every entry with a non-zero tangential force (what specimen files store).
  void export_history(PairHistory& pairs, WallHistory& walls) const;

  // Rows [first, last) of the half list that thread `thread` of a team of `threads` handles.
  // The split, fixed at each build, gives the threads equal work rather than equal rows (in a
  // settled pour sorted by height the lower half of the rows had 1.36x the touching pairs), and
  // each share begins at a clump's first subsphere, so that every clump has one thread.
  std::pair<int, int> thread_rows(int thread, int threads) const;
  // The clumps [first, last) whose subspheres are those rows.
  std::pair<int, int> thread_clumps(int thread, int threads) const;
  // Moves the split towards equal time, from each thread's time on its rows since the last
  // call (the cores of a shared machine need not run at one speed). Results do not depend on
  // the split; split_version() counts its changes (builds included).
  void rebalance(const std::vector<double>& busy_seconds);
  int split_version() const { return split_version_; }
  // The first row with an entry on clump c (its own first subsphere's row at the latest).
  int first_touching_row(int c) const { return first_touching_row_[c]; }

  int builds() const { return builds_; }
  std::size_t pair_entries() const { return partner.size(); }

  // Half list in CSR form: subsphere i's partners j > i are partner[row_start[i] ..
  // row_start[i+1]).
  std::vector<int> row_start;
  std::vector<int> partner;
  // Periodic specimens: the image x_j + h n of partner j that the entry pairs with i, as
  // PeriodicCell::image_code(n), recomputed by each build; empty for a walled specimen.
  std::vector<std::uint8_t> image;
  // Periodic specimens: 1 where row i has an entry with an image other than no_image, so that the
  // force pass walks the other rows as between walls; empty for a walled specimen.
  std::vector<std::uint8_t> row_crosses_faces;
  std::vector<Vec3> shear; // tangential force on i, one per entry
  // 0 where shear is known to be zero: the force loop then tests a pair that does not touch
  // without reading its shear (a byte instead of 24 per entry, most of a clump packing's list).
  // A build sets every entry to 1; whoever writes a shear sets its entry to 1.
  std::vector<std::uint8_t> may_hold_shear;

  // Wall list, sorted by subsphere then wall.
  std::vector<int> wall_sphere;
  std::vector<int> wall_index;
  std::vector<Vec3> wall_shear;

private:
  // The most two objects may have closed in on each other since the last build (a pair across
  // the cell's faces also by the cell's deformation).
  double closing(const Specimen& specimen) const;
  // The skin for the next list, from the fastest closing per step since the last build.
  double cheapest_skin(double closing_per_step, int spheres) const;
  // The new pair rows, with the tangential history of each pair that stays listed.
  void carry_pair_history(int spheres, std::vector<int> new_start, std::vector<int> new_partner);
  // Subspheres within radius + skin of an active wall, with the history of those kept.
  void build_wall_list(const Specimen& specimen);
  // Each row's clump and each clump's first row touching it, for the threads' row blocks; the
  // subspheres that closing() follows.
  void index_rows(const Specimen& specimen);
  // The stored records laid out as an old list, which build() matches like any history.
  void lay_out_history(const PairHistory& pairs, const WallHistory& walls);

  double skin_;
  double max_skin_;
  bool adaptive_ = false;
  std::int64_t step_at_build_ = 0;
  int listed_beyond_touching_ = 0; // at the last build
  int builds_ = 0;
  bool force_rebuild_ = true;
  bool renumbered_ = false; // the rows name the subspheres as before follow_renumbering
  bool equal_radii_ = false, sphere_packing_ = false;
  std::vector<std::int64_t> cost_prefix_; // work of rows [0, i), see build()
  std::vector<int> row_clump_;            // clump of row i's subsphere
  int clumps_ = 0;
  std::vector<int> first_touching_row_; // per clump
  std::vector<double> split_;           // thread t's rows start at work fraction split_[t]
  int split_version_ = 0;
  std::vector<Vec3> position_at_build_;
  // The subspheres whose moves since the last build bound every other's (see index_rows): of a
  // clump with its centres on one axis its two end ones, of any other all; in index order.
  std::vector<int> bounding_spheres_;
  std::array<double, 6> wall_at_build_{};
  Mat3 cell_at_build_ = Mat3::Zero(); // periodic: h at the last build
};

} // namespace g0lab
