// The pair loops, written once and kept apart from the physics: a visitor gets the indices of
// each listed entry and does the work. The orphaned `omp for` splits the rows among the
// threads of an enclosing parallel region (or runs serially outside one).
#pragma once

#include "g0lab/neighbor/neighbor_list.hpp"

namespace g0lab {

// visit(i, j, entry) for every listed subsphere pair, i < j.
template <class Visitor> void for_each_pair(const NeighborList& list, Visitor&& visit) {
  const int rows = static_cast<int>(list.row_start.size()) - 1;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < rows; ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e)
      visit(i, list.partner[e], e);
}

// visit(sphere, wall, entry) for every listed subsphere-wall pair.
template <class Visitor> void for_each_wall_pair(const NeighborList& list, Visitor&& visit) {
  const int entries = static_cast<int>(list.wall_sphere.size());
#pragma omp for schedule(static) nowait
  for (int e = 0; e < entries; ++e)
    visit(list.wall_sphere[e], list.wall_index[e], e);
}

} // namespace g0lab
