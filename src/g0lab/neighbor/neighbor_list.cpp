#include "g0lab/neighbor/neighbor_list.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

namespace g0lab {

namespace {

// Counting sort of points by their grid cell: CSR cell_start over the cells, members in order.
void sort_into_cells(const std::vector<int>& cell_of, const std::array<int, 3>& dims,
                     std::vector<int>& cell_start, std::vector<int>& members) {
  const std::size_t n = cell_of.size();
  cell_start.assign(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2] + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    ++cell_start[cell_of[i] + 1];
  std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
  members.resize(n);
  std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    members[fill[cell_of[i]]++] = static_cast<int>(i);
}

// Uniform grid of cubic cells over the subspheres' bounding box, filled by a counting sort.
struct CellGrid {
  Vec3 origin;
  double cell = 0.0;
  std::array<int, 3> dims{};
  std::vector<int> cell_of;    // per subsphere
  std::vector<int> cell_start; // CSR over cells
  std::vector<int> members;

  CellGrid(const std::vector<Vec3>& points, double cell_size) : cell(cell_size) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    origin = lo;
    for (int a = 0; a < 3; ++a)
      dims[a] = std::max(1, std::min(1024, static_cast<int>((hi[a] - lo[a]) / cell) + 1));
    cell_of.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      cell_of[i] = index(coord(points[i]));
    sort_into_cells(cell_of, dims, cell_start, members);
  }

  std::array<int, 3> coord(const Vec3& p) const {
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((p[a] - origin[a]) / cell), 0, dims[a] - 1);
    return c;
  }
  int index(const std::array<int, 3>& c) const { return (c[2] * dims[1] + c[1]) * dims[0] + c[0]; }
};

// Bins of a periodic cell in reduced coordinates s = h^-1 (x - origin), each point binned at its
// position wrapped into [0, 1)^3 and `lattice` the n with s - n wrapped. Per axis as many bins
// as the cell's perpendicular width holds bins at least `reach` wide, so that a point within
// reach of another lies in one of the 27 bins around it, triclinic cells included; at least 3,
// so that those 27 are distinct.
struct PeriodicGrid {
  std::array<int, 3> dims{};
  std::vector<std::array<int, 3>> bin, lattice; // per point
  std::vector<int> cell_start, members;
  // The members' wrapped positions (x - h lattice, inside the cell), radii and lattice steps in
  // member order, so that the search streams through a run of bins instead of gathering each
  // candidate.
  std::vector<Vec3> wrapped, member_position; // per point, per member
  std::vector<double> member_radius;
  std::vector<std::array<int, 3>> member_lattice;

  PeriodicGrid(const std::vector<Vec3>& points, const std::vector<double>& radii,
               const PeriodicCell& cell, double reach) {
    const Mat3 reduced = cell.h.inverse();
    for (int a = 0; a < 3; ++a) {
      const double width = 1.0 / reduced.row(a).norm(); // between the faces normal to s_a
      const double bins = std::floor(width / reach);
      if (bins < 3)
        throw RunError(fmt::format(
            "periodic cell too small for the neighbour cutoff: {:.4g} m between the faces across "
            "axis {}, at least 3 x {:.4g} m (two subsphere radii and the skin) needed",
            width, a, reach));
      dims[a] = static_cast<int>(std::min(bins, 1024.0));
    }
    const std::size_t n = points.size();
    bin.resize(n);
    lattice.resize(n);
    std::vector<int> cell_of(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 s = reduced * (points[i] - cell.origin);
      for (int a = 0; a < 3; ++a) {
        const double whole = std::floor(s[a]);
        lattice[i][a] = static_cast<int>(whole);
        // s - floor(s) may round up to 1: the last bin.
        bin[i][a] = std::min(static_cast<int>((s[a] - whole) * dims[a]), dims[a] - 1);
      }
      cell_of[i] = index(bin[i]);
    }
    sort_into_cells(cell_of, dims, cell_start, members);
    wrapped.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      wrapped[i] = points[i] - cell.h * Vec3(lattice[i][0], lattice[i][1], lattice[i][2]);
    member_position.resize(n);
    member_radius.resize(n);
    member_lattice.resize(n);
    for (std::size_t m = 0; m < n; ++m) {
      member_position[m] = wrapped[members[m]];
      member_radius[m] = radii[members[m]];
      member_lattice[m] = lattice[members[m]];
    }
  }

  int index(const std::array<int, 3>& c) const { return (c[2] * dims[1] + c[1]) * dims[0] + c[0]; }
};

// Work of a touching entry in units of an untouched one (a distance test): measured on the
// settled pour-spheres packing, a touching pair cost ~38 ns more than the ~5 ns of a test.
constexpr int touching_cost = 8;

// A build's work in the same units (a step's distance test of one listed pair, ~4 ns), measured
// on the dense 4000-clump AR 1.5 packing at 500 kPa on one thread: about 6.5 ms for its 24,000
// subspheres plus 39 ns per entry listed.
constexpr double build_tests_per_sphere = 65.0, build_tests_per_entry = 9.0;

// Position of j in the sorted range [first, last) of `keys`, or -1.
int find_sorted(const std::vector<int>& keys, int first, int last, int j) {
  const auto begin = keys.begin() + first, end = keys.begin() + last;
  const auto it = std::lower_bound(begin, end, j);
  return (it != end && *it == j) ? static_cast<int>(it - keys.begin()) : -1;
}

} // namespace

std::pair<int, int> NeighborList::thread_rows(int thread, int threads) const {
  const int rows = static_cast<int>(row_start.size()) - 1;
  if (threads == 1 || cost_prefix_.size() != row_start.size()) // a list not built: one thread
    return thread == 0 ? std::pair{0, rows} : std::pair{rows, rows};
  const bool measured = static_cast<int>(split_.size()) == threads + 1;
  const auto first_row = [&](int t) {
    const double fraction = measured ? split_[t] : static_cast<double>(t) / threads;
    const auto target = static_cast<std::int64_t>(fraction * cost_prefix_.back());
    int row = static_cast<int>(std::lower_bound(cost_prefix_.begin(), cost_prefix_.end(), target) -
                               cost_prefix_.begin());
    while (row > 0 && row < rows && row_clump_[row] == row_clump_[row - 1])
      ++row;
    return row;
  };
  return {first_row(thread), thread + 1 == threads ? rows : first_row(thread + 1)};
}

std::pair<int, int> NeighborList::thread_clumps(int thread, int threads) const {
  const auto [first, last] = thread_rows(thread, threads);
  const int rows = static_cast<int>(row_clump_.size());
  const auto clump_of = [&](int row) { return row < rows ? row_clump_[row] : clumps_; };
  return {clump_of(first), clump_of(last)};
}

void NeighborList::rebalance(const std::vector<double>& busy_seconds) {
  const int threads = static_cast<int>(busy_seconds.size());
  if (threads < 2 || *std::min_element(busy_seconds.begin(), busy_seconds.end()) <= 0.0)
    return;
  if (static_cast<int>(split_.size()) != threads + 1) {
    split_.resize(threads + 1);
    for (int t = 0; t <= threads; ++t)
      split_[t] = static_cast<double>(t) / threads;
  }
  // Work per second of each thread, and the shares that would take equal time; half the way
  // there per call, so that one noisy interval does not swing the split.
  std::vector<double> speed(threads);
  for (int t = 0; t < threads; ++t)
    speed[t] = (split_[t + 1] - split_[t]) / busy_seconds[t];
  const double total = std::accumulate(speed.begin(), speed.end(), 0.0);
  double target = 0.0;
  for (int t = 1; t < threads; ++t) {
    target += speed[t - 1] / total;
    split_[t] = 0.5 * split_[t] + 0.5 * target;
  }
  ++split_version_;
}

double NeighborList::cheapest_skin(double closing_per_step, int spheres) const {
  // Per step, the listed pairs beyond the touching ones cost about rho s distance tests (rho
  // from the last build) and a build B tests' worth every s / closing_per_step steps; the sum
  // is least at s = sqrt(B closing_per_step / rho).
  const double rho = listed_beyond_touching_ / skin_;
  if (rho <= 0.0)
    return max_skin_;
  const double build_work = build_tests_per_sphere * spheres +
                            build_tests_per_entry * static_cast<double>(partner.size());
  return std::clamp(std::sqrt(build_work * closing_per_step / rho), max_skin_ / 20, max_skin_);
}

bool NeighborList::needs_rebuild(const Specimen& specimen) const {
  return force_rebuild_ || renumbered_ || position_at_build_.size() != specimen.spheres.size() ||
         closing(specimen) > skin_;
}

double NeighborList::closing(const Specimen& specimen) const {
  const Vec3* now = specimen.spheres.position.data();
  const Vec3* then = position_at_build_.data();
  const int* bounding = bounding_spheres_.data();
  const int checked = static_cast<int>(bounding_spheres_.size());
  // Every subsphere bounds itself only (spheres): no index to load.
  const bool all = checked == static_cast<int>(specimen.spheres.size());
  double max_move2 = 0.0;
#pragma omp parallel reduction(max : max_move2)
  {
    // Equal blocks of the list in index order, near the rows whose positions this core holds.
    const int t = thread_id(), team = team_size();
    const int first = static_cast<int>(static_cast<std::int64_t>(checked) * t / team);
    const int last = static_cast<int>(static_cast<std::int64_t>(checked) * (t + 1) / team);
    for (int k = first; k < last; ++k) {
      const int i = all ? k : bounding[k];
      max_move2 = std::max(max_move2, (now[i] - then[i]).squaredNorm());
    }
  }
  const double max_move = std::sqrt(max_move2);
  if (specimen.cell) {
    // A pair x_j + h n - x_i also closes by (h - h_build) n; n is fixed between builds.
    const Mat3 deformation = specimen.cell->h - cell_at_build_;
    double max_shift2 = 0.0;
    for (int code = 0; code < PeriodicCell::images; ++code)
      max_shift2 = std::max(max_shift2, (deformation * PeriodicCell::lattice(code)).squaredNorm());
    return 2.0 * max_move + std::sqrt(max_shift2);
  }
  double max_wall_move = 0.0;
  for (int w = 0; w < 6; ++w)
    max_wall_move =
        std::max(max_wall_move, std::abs(specimen.box.walls[w].position - wall_at_build_[w]));
  // Two subspheres approach by at most 2 max_move; a subsphere and a wall by max_move + wall move.
  return std::max(2.0 * max_move, max_move + max_wall_move);
}

namespace {

// The partners j > i (other clumps) within contact + skin of each subsphere i, row by row, with
// each row's work: an entry costs 1, a touching one touching_cost.
struct PartnerRows {
  std::vector<int> start, partner;
  std::vector<std::uint8_t> image; // periodic only: PeriodicCell::image_code of each entry
  std::vector<int> cost;
};

// The row starts from each row's count, and the threads' blocks of entries joined in thread
// order (each thread's rows are one contiguous block of a static schedule).
template <class Entry>
std::vector<Entry> join_rows(const std::vector<int>& count,
                             const std::vector<std::vector<Entry>>& blocks,
                             std::vector<int>& start) {
  const int n = static_cast<int>(count.size());
  start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i)
    start[i + 1] = start[i] + count[i];
  std::vector<Entry> entries;
  entries.reserve(start[n]);
  for (const auto& block : blocks)
    entries.insert(entries.end(), block.begin(), block.end());
  return entries;
}

PartnerRows find_partners(const Specimen& specimen, double skin) {
  const auto& sph = specimen.spheres;
  const int n = static_cast<int>(sph.size());
  const double max_radius = n > 0 ? *std::max_element(sph.radius.begin(), sph.radius.end()) : 0.0;
  const CellGrid grid(sph.position, 2.0 * max_radius + skin);
  // Each thread collects the partners of a contiguous block of subspheres.
  std::vector<std::vector<int>> local_partner(thread_count());
  std::vector<int> count(n, 0);
  PartnerRows rows;
  rows.cost.assign(n, 0);
#pragma omp parallel
  {
    auto& mine = local_partner[thread_id()];
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const Vec3 pi_ = sph.position[i];
      const int end_of_clump = specimen.clumps.first_sphere[sph.clump[i] + 1];
      const auto c = grid.coord(pi_);
      const std::size_t row_begin = mine.size();
      // The three cells along x of each (y, z) row are consecutive, and so are their members:
      // nine ranges, not 27 cells.
      const int x_lo = std::max(c[0] - 1, 0), x_hi = std::min(c[0] + 1, grid.dims[0] - 1);
      for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, grid.dims[2] - 1); ++z)
        for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, grid.dims[1] - 1); ++y) {
          const int last = grid.cell_start[grid.index({x_hi, y, z}) + 1];
          for (int m = grid.cell_start[grid.index({x_lo, y, z})]; m < last; ++m) {
            const int j = grid.members[m];
            if (j < end_of_clump)
              continue; // j > i only, and no intra-clump contacts
            const double contact = sph.radius[i] + sph.radius[j], cut = contact + skin;
            const double d2 = (sph.position[j] - pi_).squaredNorm();
            if (d2 < cut * cut) {
              mine.push_back(j);
              rows.cost[i] += d2 < contact * contact ? touching_cost : 1;
            }
          }
        }
      std::sort(mine.begin() + row_begin, mine.end());
      count[i] = static_cast<int>(mine.size() - row_begin);
    }
  }
  rows.partner = join_rows(count, local_partner, rows.start);
  return rows;
}

// The same in a periodic cell: each subsphere i against the 27 bins around its own, across the
// faces, every partner with the image of j within reach. An entry is found as the key
// 27 j + image code, so that sorting a row by key sorts it by j.
PartnerRows find_periodic_partners(const Specimen& specimen, double skin) {
  const auto& sph = specimen.spheres;
  const PeriodicCell& cell = *specimen.cell;
  const int n = static_cast<int>(sph.size());
  const double max_radius = n > 0 ? *std::max_element(sph.radius.begin(), sph.radius.end()) : 0.0;
  const PeriodicGrid grid(sph.position, sph.radius, cell, 2.0 * max_radius + skin);
  std::vector<std::vector<std::int64_t>> local_key(thread_count());
  std::vector<int> count(n, 0);
  PartnerRows rows;
  rows.cost.assign(n, 0);
  bool out_of_cell = false;
#pragma omp parallel reduction(|| : out_of_cell)
  {
    auto& mine = local_key[thread_id()];
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const double ri = sph.radius[i];
      const int end_of_clump = specimen.clumps.first_sphere[sph.clump[i] + 1];
      const auto& b = grid.bin[i];
      const auto& li = grid.lattice[i];
      const std::size_t row_begin = mine.size();
      // The grid's arrays as locals: the entries pushed below cannot alias them.
      const int* members = grid.members.data();
      const Vec3* member_position = grid.member_position.data();
      const double* member_radius = grid.member_radius.data();
      const std::array<int, 3>* member_lattice = grid.member_lattice.data();
      // The members of the bins first .. last (consecutive in memory), reached across the faces
      // `crossed` (lattice steps per axis): between wrapped points the image of j is at
      // w_j + h crossed, and relative to their own positions it is image crossed + l_i - l_j.
      const auto scan = [&](int first, int last, const std::array<int, 3>& crossed) {
        const Vec3 from =
            grid.wrapped[i] - cell.h * Vec3(crossed[0], crossed[1], crossed[2]); // w_i - h crossed
        const int end = grid.cell_start[last + 1];
        for (int m = grid.cell_start[first]; m < end; ++m) {
          const int j = members[m];
          if (j < end_of_clump)
            continue; // j > i only, and no intra-clump contacts
          const double contact = ri + member_radius[m], cut = contact + skin;
          const double d2 = (member_position[m] - from).squaredNorm();
          if (d2 >= cut * cut)
            continue;
          const auto& lj = member_lattice[m];
          const int i0 = crossed[0] + li[0] - lj[0], i1 = crossed[1] + li[1] - lj[1],
                    i2 = crossed[2] + li[2] - lj[2];
          if (std::abs(i0) > 1 || std::abs(i1) > 1 || std::abs(i2) > 1) {
            out_of_cell = true; // a clump far outside the cell, or one spanning it
            continue;
          }
          mine.push_back(std::int64_t{PeriodicCell::images} * j +
                         PeriodicCell::image_code(i0, i1, i2));
          rows.cost[i] += d2 < contact * contact ? touching_cost : 1;
        }
      };
      // The neighbour bin b + db of axis a, wrapped, and the lattice step the wrap took.
      const auto wrap = [&](int a, int db, int& crossed) {
        const int c = b[a] + db;
        crossed = c < 0 ? -1 : (c >= grid.dims[a] ? 1 : 0);
        return c - crossed * grid.dims[a];
      };
      const int last_x = grid.dims[0] - 1;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          // The three bins along x are one run of members unless one of them is across a face
          // (dims >= 3: never both).
          std::array<int, 3> crossed{0, 0, 0};
          const int y = wrap(1, dy, crossed[1]), z = wrap(2, dz, crossed[2]);
          const int lo = std::max(b[0] - 1, 0), hi = std::min(b[0] + 1, last_x);
          scan(grid.index({lo, y, z}), grid.index({hi, y, z}), crossed);
          if (b[0] == 0 || b[0] == last_x) {
            crossed[0] = b[0] == 0 ? -1 : 1;
            const int across = grid.index({b[0] == 0 ? last_x : 0, y, z});
            scan(across, across, crossed);
          }
        }
      std::sort(mine.begin() + row_begin, mine.end());
      count[i] = static_cast<int>(mine.size() - row_begin);
    }
  }
  if (out_of_cell)
    throw RunError("neighbour list: a clump lies outside the periodic cell or spans it (wrap "
                   "the clumps into the cell before building, or make the cell larger)");
  const std::vector<std::int64_t> keys = join_rows(count, local_key, rows.start);
  rows.partner.resize(keys.size());
  rows.image.resize(keys.size());
  for (std::size_t e = 0; e < keys.size(); ++e) {
    rows.partner[e] = static_cast<int>(keys[e] / PeriodicCell::images);
    rows.image[e] = static_cast<std::uint8_t>(keys[e] % PeriodicCell::images);
  }
  return rows;
}

} // namespace

void NeighborList::wrap_into_cell(Specimen& specimen) {
  if (!specimen.cell)
    return;
  const PeriodicCell& cell = *specimen.cell;
  const Mat3 reduced = cell.h.inverse();
  auto& clumps = specimen.clumps;
  // The rebuild test's reference moves with the clump, so that the closing since the last build
  // (which the next build's skin follows) does not see the jump.
  const bool tracked = position_at_build_.size() == specimen.spheres.size();
  for (int c = 0; c < static_cast<int>(clumps.size()); ++c) {
    const Vec3 n = (reduced * (clumps.position[c] - cell.origin)).array().floor().matrix();
    if (n == Vec3::Zero())
      continue;
    // The clump becomes its image x - h n, which moves at v - h_rate n.
    const Vec3 shift = cell.h * n;
    clumps.position[c] -= shift;
    clumps.velocity[c] -= cell.h_rate * n;
    specimen.place_spheres(c);
    if (tracked)
      for (int s = clumps.first_sphere[c]; s < clumps.first_sphere[c + 1]; ++s)
        position_at_build_[s] -= shift;
  }
}

void NeighborList::build(const Specimen& specimen) {
  const auto& sph = specimen.spheres;
  const int n = static_cast<int>(sph.size());
  const std::int64_t steps = specimen.step - step_at_build_;
  if (adaptive_ && !force_rebuild_ && position_at_build_.size() == sph.size() && steps > 0)
    skin_ = cheapest_skin(closing(specimen) / steps, n);
  PartnerRows rows =
      specimen.cell ? find_periodic_partners(specimen, skin_) : find_partners(specimen, skin_);
  equal_radii_ = std::adjacent_find(sph.radius.begin(), sph.radius.end(), std::not_equal_to<>()) ==
                 sph.radius.end();
  sphere_packing_ = equal_radii_ &&
                    std::all_of(specimen.clumps.is_sphere.begin(), specimen.clumps.is_sphere.end(),
                                [](std::uint8_t sphere) { return sphere != 0; });
  cost_prefix_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i)
    cost_prefix_[i + 1] = cost_prefix_[i] + rows.cost[i];
  const std::int64_t touching = (cost_prefix_[n] - rows.start[n]) / (touching_cost - 1);
  listed_beyond_touching_ = static_cast<int>(rows.start[n] - touching);
  carry_pair_history(n, std::move(rows.start), std::move(rows.partner));
  image = std::move(rows.image);
  row_crosses_faces.assign(specimen.cell ? n : 0, 0);
  for (int i = 0; i < static_cast<int>(row_crosses_faces.size()); ++i)
    for (int e = row_start[i]; e < row_start[i + 1]; ++e)
      row_crosses_faces[i] |= image[e] != PeriodicCell::no_image;
  build_wall_list(specimen);
  index_rows(specimen);
  position_at_build_ = sph.position;
  step_at_build_ = specimen.step;
  for (int w = 0; w < 6; ++w)
    wall_at_build_[w] = specimen.box.walls[w].position;
  if (specimen.cell)
    cell_at_build_ = specimen.cell->h;
  force_rebuild_ = renumbered_ = false;
  ++builds_;
}

void NeighborList::carry_pair_history(int n, std::vector<int> new_start,
                                      std::vector<int> new_partner) {
  std::vector<Vec3> new_shear(new_partner.size(), Vec3::Zero());
  // Rows of the old list (a seeded list may have fewer rows than there are subspheres).
  const int old_rows = std::min(n, row_start.empty() ? 0 : static_cast<int>(row_start.size()) - 1);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < old_rows; ++i)
    for (int e = new_start[i]; e < new_start[i + 1]; ++e) {
      const int old = find_sorted(partner, row_start[i], row_start[i + 1], new_partner[e]);
      if (old >= 0)
        new_shear[e] = shear[old];
    }
  row_start = std::move(new_start);
  partner = std::move(new_partner);
  shear = std::move(new_shear);
  may_hold_shear.assign(partner.size(), 1);
}

void NeighborList::build_wall_list(const Specimen& specimen) {
  const auto& sph = specimen.spheres;
  std::vector<int> ws, wi;
  std::vector<Vec3> wsh;
  std::size_t old = 0;
  const int listed = specimen.cell ? 0 : static_cast<int>(sph.size()); // no walls in a cell
  for (int i = 0; i < listed; ++i)
    for (int w = 0; w < 6; ++w) {
      const Wall& wall = specimen.box.walls[w];
      if (!wall.active)
        continue;
      const double gap = wall.inward_sign() * (sph.position[i][wall.axis] - wall.position);
      if (gap >= sph.radius[i] + skin_)
        continue;
      ws.push_back(i);
      wi.push_back(w);
      while (old < wall_sphere.size() &&
             (wall_sphere[old] < i || (wall_sphere[old] == i && wall_index[old] < w)))
        ++old;
      const bool kept = old < wall_sphere.size() && wall_sphere[old] == i && wall_index[old] == w;
      wsh.push_back(kept ? wall_shear[old] : Vec3::Zero());
    }
  wall_sphere = std::move(ws);
  wall_index = std::move(wi);
  wall_shear = std::move(wsh);
}

void NeighborList::index_rows(const Specimen& specimen) {
  const auto& sph = specimen.spheres;
  row_clump_ = sph.clump;
  clumps_ = static_cast<int>(specimen.clumps.size());
  first_touching_row_.resize(clumps_);
  for (int c = 0; c < clumps_; ++c)
    first_touching_row_[c] = specimen.clumps.first_sphere[c];
  for (int i = 0; i < static_cast<int>(sph.size()); ++i)
    for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
      int& first = first_touching_row_[sph.clump[partner[e]]];
      first = std::min(first, i);
    }
  ++split_version_;
  // A clump whose subsphere centres lie on its axis moves each of them by an average of its two
  // end ones' moves, weighted by where it lies between them (a rigid body's motion is affine in
  // the body frame), which is no longer than the longer of the two: those two bound the rest.
  bounding_spheres_.clear();
  const auto& c = specimen.clumps;
  for (int k = 0; k < clumps_; ++k) {
    const int first = c.first_sphere[k], last = c.first_sphere[k + 1];
    const int axis = c.line_axis[k];
    if (axis < 0 || last - first <= 2) {
      for (int i = first; i < last; ++i)
        bounding_spheres_.push_back(i);
      continue;
    }
    const auto along = [&](int i) { return sph.body_offset[i][axis]; };
    int low = first, high = first;
    for (int i = first; i < last; ++i) {
      low = along(i) < along(low) ? i : low;
      high = along(i) > along(high) ? i : high;
    }
    bounding_spheres_.push_back(std::min(low, high));
    if (high != low)
      bounding_spheres_.push_back(std::max(low, high));
  }
}

void NeighborList::seed_history(const PairHistory& pairs, const WallHistory& walls) {
  lay_out_history(pairs, walls);
  force_rebuild_ = true;
}

void NeighborList::follow_renumbering(const PairHistory& pairs, const WallHistory& walls,
                                      const std::vector<int>& new_sphere) {
  lay_out_history(pairs, walls);
  if (position_at_build_.size() != new_sphere.size()) { // no build of these subspheres
    position_at_build_.clear();
    bounding_spheres_.clear();
  } else {
    std::vector<Vec3> renumbered(position_at_build_.size());
    for (std::size_t i = 0; i < new_sphere.size(); ++i)
      renumbered[new_sphere[i]] = position_at_build_[i];
    position_at_build_ = std::move(renumbered);
    for (int& i : bounding_spheres_)
      i = new_sphere[i];
    std::sort(bounding_spheres_.begin(), bounding_spheres_.end());
  }
  renumbered_ = true;
}

void NeighborList::lay_out_history(const PairHistory& pairs, const WallHistory& walls) {
  int n = 0;
  for (const auto& p : pairs.pair)
    n = std::max(n, p[0] + 1);
  std::vector<std::size_t> order(pairs.pair.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return pairs.pair[a] < pairs.pair[b]; });
  row_start.assign(1, 0);
  partner.clear();
  shear.clear();
  for (std::size_t k : order) {
    while (static_cast<int>(row_start.size()) <= pairs.pair[k][0])
      row_start.push_back(static_cast<int>(partner.size()));
    partner.push_back(pairs.pair[k][1]);
    shear.push_back(pairs.shear[k]);
  }
  while (static_cast<int>(row_start.size()) <= n)
    row_start.push_back(static_cast<int>(partner.size()));
  std::vector<std::size_t> worder(walls.pair.size());
  std::iota(worder.begin(), worder.end(), 0);
  std::sort(worder.begin(), worder.end(),
            [&](auto a, auto b) { return walls.pair[a] < walls.pair[b]; });
  wall_sphere.clear();
  wall_index.clear();
  wall_shear.clear();
  for (std::size_t k : worder) {
    wall_sphere.push_back(walls.pair[k][0]);
    wall_index.push_back(walls.pair[k][1]);
    wall_shear.push_back(walls.shear[k]);
  }
}

void NeighborList::export_history(PairHistory& pairs, WallHistory& walls) const {
  pairs = {};
  walls = {};
  const int n = static_cast<int>(row_start.size()) - 1;
  for (int i = 0; i < n; ++i)
    for (int e = row_start[i]; e < row_start[i + 1]; ++e)
      if (shear[e].squaredNorm() > 0.0) {
        pairs.pair.push_back({i, partner[e]});
        pairs.shear.push_back(shear[e]);
      }
  for (std::size_t e = 0; e < wall_sphere.size(); ++e)
    if (wall_shear[e].squaredNorm() > 0.0) {
      walls.pair.push_back({wall_sphere[e], wall_index[e]});
      walls.shear.push_back(wall_shear[e]);
    }
}

} // namespace g0lab
