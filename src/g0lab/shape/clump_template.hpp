// Clump templates: the rigid shape of a particle as a union of spheres, with the mass properties
// of the union (overlaps counted once) in its principal body frame.
#pragma once

#include "g0lab/core/types.hpp"

#include <string>
#include <vector>

namespace g0lab::shape {

struct ClumpTemplate {
  std::string name;                 // e.g. "AR1.50" or "user"
  double aspect_ratio = 1.0;        // (longest extent)/(shortest extent) along principal axes
  std::vector<Vec3> sphere_centres; // body frame: union centroid at origin, long axis = body x
  std::vector<double> sphere_radii; // m
  double volume = 0.0;              // m^3, volume of the UNION (never the sum)
  Vec3 inertia_per_density = Vec3::Zero(); // principal moments / density, m^5, about body x, y, z
  double bounding_radius = 0.0;            // max over spheres of |centre| + radius
  // 0 for exact (collinear) templates; otherwise the integrator's estimate of the relative error
  // of the volume and of each principal moment.
  double volume_relative_error = 0.0;

  double mass(double density) const { return density * volume; }
  Vec3 inertia(double density) const { return density * inertia_per_density; }
  // The body axis that holds every sphere centre (the other two coordinates exactly zero), or
  // -1 (a single centred sphere lies on all three: 0).
  int line_axis() const {
    for (int axis = 0; axis < 3; ++axis) {
      bool on_line = true;
      for (const Vec3& c : sphere_centres)
        on_line = on_line && c[(axis + 1) % 3] == 0.0 && c[(axis + 2) % 3] == 0.0;
      if (on_line)
        return axis;
    }
    return -1;
  }
};

// Collinear chain of n equal overlapping spheres on body x, evenly spaced by s, with aspect
// ratio AR = (2r + (n-1)s)/(2r), scaled so the union volume equals that of a sphere of radius
// equivalent_radius. Volume and inertia are exact. n = 1 gives a sphere. Named "AR<ar>-n<n>".
// Throws InputError("specimen.aspect_ratio") for AR < 1, n < 1, n = 1 with AR != 1, or s >= 2r;
// InputError("specimen.equivalent_radius") for a radius that is not positive.
ClumpTemplate collinear_template(double aspect_ratio, int n_spheres, double equivalent_radius);

// The protocol's shapes: AR 1.0, 1.25, 1.5, 1.75, 2.0, 2.5 with n = 1, 5, 6, 7, 9, 13 subspheres,
// named "AR1.50" etc. Any other AR throws InputError("specimen.aspect_ratio").
ClumpTemplate protocol_template(double aspect_ratio, double equivalent_radius = 1e-3);

// Union of arbitrary spheres given in any frame (user templates). Volume, centroid and inertia
// tensor are integrated numerically, the tensor is diagonalised, and the spheres are expressed in
// the principal frame (centroid at origin, smallest moment about body x, right-handed). If
// target_volume > 0 the template is scaled uniformly to that union volume. `resolution` is the
// number of lattice spacings across the wider side of the bounding box normal to its longest
// edge (the chords along that edge are exact, see clump_template.cpp); the default gives
// a relative error of order 1e-5 and a stated error of order 1e-4. Throws
// InputError("specimen.template") on empty lists, size mismatch, non-finite centres, non-positive
// radii. Disconnected unions are allowed.
ClumpTemplate union_template(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                             double target_volume = 0.0, int resolution = 160);

} // namespace g0lab::shape
