// The order in which clumps are stored: by cubic bins of a grid, layer by layer (z, then y, then
// x), so that neighbours in space sit close in memory and each thread's block of rows is a slab.
#pragma once

#include "g0lab/core/types.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <vector>

namespace g0lab {

// The indices of `points` sorted by the bin of side `bin` (from `origin`) each lies in, points
// of one bin in their given order.
inline std::vector<int> cell_order(const std::vector<Vec3>& points, const Vec3& origin,
                                   double bin) {
  const auto key = [&](const Vec3& p) {
    const Vec3 c = ((p - origin) / bin).array().floor();
    return std::array<double, 3>{c[2], c[1], c[0]};
  };
  std::vector<std::array<double, 3>> keys(points.size());
  std::transform(points.begin(), points.end(), keys.begin(), key);
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  return order;
}

} // namespace g0lab
