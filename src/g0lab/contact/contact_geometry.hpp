// Geometry of one subsphere contact, shared by the force kernel, the diagnostics and the
// linear-response assembly so that all three see the same normal, overlap and contact point.
#pragma once

#include "g0lab/state/specimen.hpp"

namespace g0lab::contact {

struct ContactGeometry {
  Vec3 normal;    // unit, from body 1 towards body 2 (for walls: from the sphere into the wall)
  double overlap; // > 0 when touching
  double radius;  // effective radius R*
  Vec3 arm1;      // contact point minus centroid of clump 1
  Vec3 arm2;      // contact point minus centroid of clump 2 (unused for walls)
  bool touching() const { return overlap > 0.0; }
};

// Subspheres i and j (different clumps) whose centres are d apart (d from i to j or to the
// image of j). Returns overlap <= 0 when apart.
inline ContactGeometry sphere_pair_geometry_at(const SphereArrays& s, int i, int j, const Vec3& d) {
  ContactGeometry g;
  const double reach = s.radius[i] + s.radius[j];
  const double dist2 = d.squaredNorm();
  if (dist2 >= reach * reach) {
    g.overlap = -1.0;
    return g;
  }
  const double dist = std::sqrt(dist2);
  g.normal = d * (1.0 / dist); // one division, not three
  g.overlap = reach - dist;
  g.radius = s.radius[i] * s.radius[j] / reach;
  g.arm1 = s.arm[i] + (s.radius[i] - 0.5 * g.overlap) * g.normal;
  g.arm2 = s.arm[j] - (s.radius[j] - 0.5 * g.overlap) * g.normal;
  return g;
}

// Subspheres i and j (different clumps). Returns overlap <= 0 when apart.
inline ContactGeometry sphere_pair_geometry(const SphereArrays& s, int i, int j) {
  return sphere_pair_geometry_at(s, i, j, s.position[j] - s.position[i]);
}

// Subsphere i and the image x_j + shift of subsphere j in a periodic cell (shift = h n,
// PeriodicCell::shift of the list entry's image code); arm2 is the same from the image's centroid.
inline ContactGeometry sphere_pair_geometry(const SphereArrays& s, int i, int j,
                                            const Vec3& shift) {
  return sphere_pair_geometry_at(s, i, j, s.position[j] + shift - s.position[i]);
}

// Subsphere i against a planar wall (a half-space of the same material: R* = r).
inline ContactGeometry sphere_wall_geometry(const SphereArrays& s, int i, const Wall& wall) {
  ContactGeometry g;
  const double gap = wall.inward_sign() * (s.position[i][wall.axis] - wall.position);
  g.overlap = s.radius[i] - gap;
  if (g.overlap <= 0.0)
    return g;
  g.normal = Vec3::Zero();
  g.normal[wall.axis] = -wall.inward_sign();
  g.radius = s.radius[i];
  g.arm1 = s.arm[i] + (s.radius[i] - 0.5 * g.overlap) * g.normal;
  g.arm2 = Vec3::Zero();
  return g;
}

} // namespace g0lab::contact
