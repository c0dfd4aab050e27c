// The Verlet list against brute force on random clumps, the rebuild criterion, and the
// contact history carried across rebuilds.
#include "../support/specimens.hpp"
#include "../support/sphere_pairs.hpp"

#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/protocol/generation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

namespace g0lab {
namespace {

// 400 AR 1.75 clumps placed at random, then pulled 10 % together so many overlap.
Specimen random_clumps() {
  Specimen s = test::generated_specimen(400, 1.75, 7);
  const Vec3 centre = 0.5 * Vec3::Constant(s.box.length(0));
  for (auto& x : s.clumps.position)
    x = centre + 0.9 * (x - centre);
  s.update_sphere_positions();
  return s;
}

std::set<std::pair<int, int>> listed(const NeighborList& list) {
  std::set<std::pair<int, int>> out;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e)
      out.insert({i, list.partner[e]});
  return out;
}

std::set<std::pair<int, int>> brute_force(const Specimen& s, double reach) {
  std::set<std::pair<int, int>> out;
  const auto& sp = s.spheres;
  test::for_each_sphere_pair(s, [&](int i, int j) {
    const double cut = sp.radius[i] + sp.radius[j] + reach;
    if ((sp.position[i] - sp.position[j]).squaredNorm() < cut * cut)
      out.insert({i, j});
  });
  return out;
}

TEST(NeighborList, MatchesBruteForceAndNeverPairsSpheresOfOneClump) {
  const Specimen s = random_clumps();
  const double skin = 0.1e-3;
  NeighborList list(skin);
  list.build(s);
  const auto expected = brute_force(s, skin);
  EXPECT_GT(brute_force(s, 0.0).size(), 100u); // the case has real contacts
  EXPECT_EQ(listed(list), expected);
}

// The pair loop's split among threads: contiguous, covering every row once, each share starting
// at a clump's first subsphere (a clump has one thread), and equal in work (untouched entry 1,
// touching entry 8) to within the largest clump's rows, which cannot be split.
TEST(NeighborList, SplitsTheRowsIntoEqualWorkForEachThread) {
  const Specimen s = random_clumps();
  NeighborList list(0.1e-3);
  list.build(s);
  const auto& sp = s.spheres;
  const int rows = static_cast<int>(list.row_start.size()) - 1;
  std::vector<long> work(rows, 0), clump_work(s.clumps.size(), 0);
  for (int i = 0; i < rows; ++i) {
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const int j = list.partner[e];
      const double touch = sp.radius[i] + sp.radius[j];
      work[i] += (sp.position[i] - sp.position[j]).squaredNorm() < touch * touch ? 8 : 1;
    }
    clump_work[sp.clump[i]] += work[i];
  }
  const long total = std::accumulate(work.begin(), work.end(), 0L);
  const long largest = *std::max_element(clump_work.begin(), clump_work.end());
  for (int threads : {1, 2, 3, 5}) {
    int next = 0;
    for (int t = 0; t < threads; ++t) {
      const auto [first, last] = list.thread_rows(t, threads);
      EXPECT_EQ(first, next) << threads << " threads, thread " << t;
      EXPECT_LE(first, last);
      if (first < rows && first > 0) {
        EXPECT_NE(sp.clump[first], sp.clump[first - 1]) << threads << " threads, thread " << t;
      }
      next = last;
      const long mine = std::accumulate(work.begin() + first, work.begin() + last, 0L);
      EXPECT_NEAR(mine, total / threads, largest) << threads << " threads, thread " << t;
    }
    EXPECT_EQ(next, rows) << threads << " threads";
  }
}

// Moves the clumps step by step (`move(k)`, then their subspheres are placed), rebuilding
// when the list asks; every touching pair must be listed at every `check_every`-th step (a
// missed pair stays missed until the next rebuild). Returns the rebuilds and the skins used.
template <class Move>
std::pair<int, std::set<double>> move_and_check(NeighborList& list, Specimen& s, int steps,
                                                Move&& move, int check_every = 1) {
  list.build(s);
  int rebuilds = 0;
  std::set<double> skins{list.skin()};
  for (int k = 0; k < steps; ++k) {
    ++s.step;
    move(k);
    s.update_sphere_positions();
    if (list.needs_rebuild(s)) {
      list.build(s);
      skins.insert(list.skin());
      ++rebuilds;
    }
    if (k % check_every != 0)
      continue;
    const auto have = listed(list);
    for (const auto& p : brute_force(s, 0.0))
      if (!have.count(p)) {
        ADD_FAILURE() << "pair " << p.first << "-" << p.second << " not listed at step " << k;
        return {rebuilds, skins};
      }
  }
  return {rebuilds, skins};
}

TEST(NeighborList, StaysCompleteUntilItAsksForARebuild) {
  Specimen s = random_clumps();
  const double skin = 0.1e-3;
  NeighborList list(skin);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> step(0.0, 0.02 * skin);
  const auto [rebuilds, skins] = move_and_check(list, s, 200, [&](int) {
    for (auto& x : s.clumps.position)
      x += Vec3(step(rng), step(rng), step(rng));
    for (auto& q : s.clumps.orientation)
      q = (q * Quat(Eigen::AngleAxisd(step(rng) / 1e-3, Vec3::UnitZ()))).normalized();
  });
  EXPECT_GT(rebuilds, 0);
  EXPECT_LT(rebuilds, 100);
  EXPECT_EQ(skins.size(), 1u);
}

// The test follows only the end subspheres of a clump whose centres lie on its axis (the others
// move less): a clump turned about its centre, which its middle subspheres barely leave, asks
// for a rebuild once its end ones have moved half the skin (two subspheres may close by twice
// their moves), and not before.
TEST(NeighborList, AClumpTurningAboutItsCentreAsksForARebuildByItsEndSubspheres) {
  Specimen s = random_clumps();
  const double skin = 0.1e-3;
  NeighborList list(skin);
  list.build(s);
  const auto& c = s.clumps;
  ASSERT_GE(c.first_sphere[1] - c.first_sphere[0], 3);
  ASSERT_EQ(c.line_axis[0], 0);
  double end_arm = 0.0;
  for (int i = c.first_sphere[0]; i < c.first_sphere[1]; ++i)
    end_arm = std::max(end_arm, s.spheres.body_offset[i].norm());
  const Quat start = c.orientation[0];
  for (const double fraction : {0.49, 0.51}) {
    // An end subsphere moves by 2 r sin(angle / 2) = fraction * skin.
    const double angle = 2.0 * std::asin(fraction * skin / (2.0 * end_arm));
    s.clumps.orientation[0] = (start * Quat(Eigen::AngleAxisd(angle, Vec3::UnitY()))).normalized();
    s.update_sphere_positions();
    EXPECT_EQ(list.needs_rebuild(s), fraction > 0.5) << fraction;
  }
}

TEST(NeighborList, AnAdaptedSkinStaysComplete) {
  Specimen s = random_clumps();
  const double skin = 0.5e-3; // thick, so that the cheapest skin lies well inside the range
  NeighborList list(skin);
  list.adapt_skin();
  // Each clump drifts in its own direction and spins, fast for 100 steps and then at a tenth of
  // the speed, so that the cheapest skin changes (and the slow part rebuilds at a thin skin).
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<Vec3> direction(s.clumps.size());
  for (auto& d : direction)
    d = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
  const auto [rebuilds, skins] = move_and_check(
      list, s, 700,
      [&](int k) {
        const double speed = k < 100 ? 5e-6 : 5e-7; // m per step
        for (std::size_t c = 0; c < s.clumps.size(); ++c) {
          s.clumps.position[c] += speed * direction[c];
          s.clumps.orientation[c] =
              (s.clumps.orientation[c] * Quat(Eigen::AngleAxisd(speed / 1e-3, direction[c])))
                  .normalized();
        }
      },
      4);
  EXPECT_GT(rebuilds, 5);
  EXPECT_GT(skins.size(), 2u);
  EXPECT_GE(*skins.begin(), skin / 20);
  EXPECT_LT(*skins.begin(), skin / 2);
  EXPECT_LE(*skins.rbegin(), skin);
}

TEST(NeighborList, CarriesTheShearHistoryOfSurvivingPairsAcrossRebuilds) {
  Specimen s = random_clumps();
  NeighborList list(0.1e-3);
  list.build(s);
  std::map<std::pair<int, int>, Vec3> stored;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      list.shear[e] = Vec3(i, list.partner[e], 1.0);
      stored[{i, list.partner[e]}] = list.shear[e];
    }
  for (auto& x : s.clumps.position)
    x *= 1.0001; // small move, forced rebuild
  s.update_sphere_positions();
  list.build(s);
  int survivors = 0;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const auto it = stored.find({i, list.partner[e]});
      if (it == stored.end()) {
        EXPECT_EQ(list.shear[e], Vec3::Zero());
      } else {
        EXPECT_EQ(list.shear[e], it->second);
        ++survivors;
      }
    }
  EXPECT_GT(survivors, 100);
  // Export and seed into a fresh list: the same records come back.
  PairHistory pairs;
  WallHistory walls;
  list.export_history(pairs, walls);
  NeighborList fresh(0.1e-3);
  fresh.seed_history(pairs, walls);
  fresh.build(s);
  PairHistory again;
  fresh.export_history(again, walls);
  EXPECT_EQ(again.pair, pairs.pair);
  EXPECT_EQ(again.shear, pairs.shear);
}

} // namespace
} // namespace g0lab
