// The brute-force side of the neighbour-list tests: every pair of subspheres of two clumps.
#pragma once

#include "g0lab/state/specimen.hpp"

namespace g0lab::test {

// visit(i, j) for every pair i < j of subspheres of different clumps.
template <class Visit> void for_each_sphere_pair(const Specimen& s, Visit&& visit) {
  const auto& sp = s.spheres;
  for (int i = 0; i < static_cast<int>(sp.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(sp.size()); ++j)
      if (sp.clump[i] != sp.clump[j])
        visit(i, j);
}

} // namespace g0lab::test
