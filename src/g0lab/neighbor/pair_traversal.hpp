// The pair loops, written once and kept apart from the physics: a visitor gets the indices of
// each listed entry and does the work. Inside a parallel region each thread takes its share
// (outside one, the caller does all of it).
#pragma once

#include "g0lab/core/parallel.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"

namespace g0lab {

// visit(i, j, entry) for every listed subsphere pair, i < j.
template <class Visitor> void for_each_pair(const NeighborList& list, Visitor&& visit) {
  const auto [first, last] = list.thread_rows(thread_id(), team_size());
  for (int i = first; i < last; ++i)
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
