// Orientation distribution of the clumps' long axes (body x), as in a deposition-angle study:
// the angle to +x, and the angle of the axis projected on the x-z plane.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <vector>

namespace g0lab {

struct OrientationHistogram {
  double bin_width_deg = 10.0;
  std::vector<int> angle_to_x; // bins over [0, 90] deg: acos |a . x|
  std::vector<int>
      xz_projection; // bins over [0, 180) deg: atan2(a_z, a_x) folded (axes are unsigned)
};

OrientationHistogram orientation_histogram(const Specimen& specimen, double bin_width_deg = 10.0);

} // namespace g0lab
