// The Verlet list of a periodic cell against a brute-force search over every image, in a cubic
// and in a sheared cell, while the clumps drift across the faces and the cell deforms.
#include "../support/periodic_specimens.hpp"
#include "../support/sphere_pairs.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

namespace g0lab {
namespace {

using ImagePair = std::tuple<int, int, int>; // i, j > i, image code of j

std::set<ImagePair> listed(const NeighborList& list) {
  std::set<ImagePair> out;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e)
      out.insert({i, list.partner[e], list.image[e]});
  return out;
}

// Every subsphere pair of different clumps and every image x_j + h n, n in {-1, 0, 1}^3, within
// reach; at most one image of a pair may be (the minimum image: the cell is wider than two
// cutoffs).
std::set<ImagePair> brute_force(const Specimen& s, double reach) {
  std::set<ImagePair> out;
  const auto& sp = s.spheres;
  test::for_each_sphere_pair(s, [&](int i, int j) {
    const double cut = sp.radius[i] + sp.radius[j] + reach;
    int images = 0;
    for (int code = 0; code < PeriodicCell::images; ++code)
      if ((sp.position[j] + s.cell->shift(code) - sp.position[i]).squaredNorm() < cut * cut) {
        out.insert({i, j, code});
        ++images;
      }
    EXPECT_LE(images, 1) << "pair " << i << "-" << j;
  });
  return out;
}

int across_faces(const std::set<ImagePair>& pairs) {
  int n = 0;
  for (const auto& p : pairs)
    n += std::get<2>(p) != PeriodicCell::no_image;
  return n;
}

TEST(PeriodicNeighborList, MatchesBruteForceOverEveryImageInCubicAndShearedCells) {
  for (double tilt : {0.0, 0.3}) {
    const Specimen s = test::periodic_specimen(200, 1.75, 7, 0.9, tilt);
    const double skin = 0.1e-3;
    NeighborList list(skin);
    list.build(s);
    const auto expected = brute_force(s, skin);
    const auto touching = brute_force(s, 0.0);
    EXPECT_GT(touching.size(), 100u) << "tilt " << tilt; // real contacts
    EXPECT_GT(across_faces(touching), 20) << "tilt " << tilt;
    EXPECT_EQ(listed(list), expected) << "tilt " << tilt;
    EXPECT_TRUE(list.wall_sphere.empty()); // the walls take no part
  }
}

TEST(PeriodicNeighborList, RefusesACellNarrowerThanThreeCutoffs) {
  Specimen s = test::periodic_specimen(20, 1.5, 3, 1.0);
  s.cell->h(0, 0) = 3.5e-3; // the cutoff (2 subsphere radii and the skin) is above 1.2 mm
  NeighborList list(0.1e-3);
  EXPECT_THROW(list.build(s), RunError);
}

// The clumps drift along x and jitter while the cell shears (its z edge turning towards y) and
// shortens along z; every few steps all touching pairs must be listed with their image. The
// list is rebuilt when it asks, each clump wrapped into the cell first.
TEST(PeriodicNeighborList, StaysCompleteUntilItAsksForARebuildWhileClumpsAndCellMove) {
  Specimen s = test::periodic_specimen(150, 1.5, 5, 0.9, 0.1);
  const double skin = 0.1e-3;
  const double length = s.cell->h(0, 0);
  NeighborList list(skin);
  list.wrap_into_cell(s);
  list.build(s);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.02 * skin);
  const int steps = 300;
  const Vec3 drift(0.4 * length / steps, 0.0, 0.0);
  Mat3 rate = Mat3::Zero(); // per step
  rate(1, 2) = 0.1 * length / steps;
  rate(2, 2) = -0.03 * length / steps;
  int rebuilds = 0, wrapped = 0;
  for (int k = 0; k < steps; ++k) {
    ++s.step;
    for (auto& x : s.clumps.position)
      x += drift + Vec3(jitter(rng), jitter(rng), jitter(rng));
    for (auto& q : s.clumps.orientation)
      q = (q * Quat(Eigen::AngleAxisd(jitter(rng) / 1e-3, Vec3::UnitZ()))).normalized();
    s.cell->h += rate;
    s.update_sphere_positions();
    if (list.needs_rebuild(s)) {
      const std::vector<Vec3> before = s.clumps.position;
      list.wrap_into_cell(s);
      for (std::size_t c = 0; c < before.size(); ++c)
        wrapped += before[c] != s.clumps.position[c];
      list.build(s);
      ++rebuilds;
    }
    if (k % 10 != 0)
      continue;
    const auto have = listed(list);
    for (const auto& p : brute_force(s, 0.0))
      if (!have.count(p)) {
        ADD_FAILURE() << "pair " << std::get<0>(p) << "-" << std::get<1>(p) << " image "
                      << std::get<2>(p) << " not listed at step " << k;
        return;
      }
  }
  EXPECT_GT(rebuilds, 10);
  EXPECT_GT(wrapped, 30); // the drift takes many clumps across the x faces
}

} // namespace
} // namespace g0lab
