// The wall-pair loop, kept apart from the physics: a visitor gets the indices of each listed
// subsphere-wall entry of a block of rows and does the work. (The subsphere-pair pass is
// ContactForces::compute's own: it stages touching pairs for the batched law.)
#pragma once

#include "g0lab/core/parallel.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"

#include <algorithm>

namespace g0lab {

// visit(sphere, wall, entry) for every listed subsphere-wall pair of the subspheres in rows
// [first_row, last_row) (the wall list is sorted by subsphere).
template <class Visitor>
void for_each_wall_pair(const NeighborList& list, int first_row, int last_row, Visitor&& visit) {
  const auto& spheres = list.wall_sphere;
  const int first = static_cast<int>(std::lower_bound(spheres.begin(), spheres.end(), first_row) -
                                     spheres.begin());
  const int last = static_cast<int>(std::lower_bound(spheres.begin(), spheres.end(), last_row) -
                                    spheres.begin());
  for (int e = first; e < last; ++e)
    visit(spheres[e], list.wall_index[e], e);
}

} // namespace g0lab
