// Periodic specimens for the tests of the neighbour list and the forces in a periodic cell.
#pragma once

#include "specimens.hpp"

namespace g0lab::test {

// `particles` clumps of a generated specimen moved into a periodic cell: the span of their
// centres per axis (the generated clumps keep off the walls; with no gap at the faces the pairs
// across them are as close as inside), times `squeeze` (below 1 for many overlaps), its z edge
// leaning along y by `tilt` of its length (a sheared, triclinic cell), friction 0.5, no gravity.
inline Specimen periodic_specimen(int particles, double aspect_ratio, std::uint64_t seed,
                                  double squeeze, double tilt = 0.0) {
  Specimen s = generated_specimen(particles, aspect_ratio, seed);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& x : s.clumps.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const Vec3 span = hi - lo;
  PeriodicCell cell;
  cell.h = squeeze * span.asDiagonal();
  cell.h(1, 2) = tilt * cell.h(2, 2);
  cell.origin = lo;
  for (auto& x : s.clumps.position)
    x = cell.origin + cell.h * (x - lo).cwiseQuotient(span);
  s.cell = cell;
  s.update_sphere_positions();
  s.material.friction = 0.5;
  return s;
}

} // namespace g0lab::test
