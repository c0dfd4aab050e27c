// The pair loops, written once and kept apart from the physics: a visitor gets the indices of
// each listed entry and does the work. Inside a parallel region each thread takes its share,
// the rows of NeighborList::thread_rows (outside one, the caller does all of it).
#pragma once

#include "g0lab/core/parallel.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"

#include <algorithm>

namespace g0lab {

// visit(i, j, entry) for every listed subsphere pair, i < j.
template <class Visitor> void for_each_pair(const NeighborList& list, Visitor&& visit) {
  const auto [first, last] = list.thread_rows(thread_id(), team_size());
  for (int i = first; i < last; ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e)
      visit(i, list.partner[e], e);
}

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
