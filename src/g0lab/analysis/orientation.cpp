#include "g0lab/analysis/orientation.hpp"

#include <algorithm>
#include <cmath>

namespace g0lab {

OrientationHistogram orientation_histogram(const Specimen& specimen, double bin_width_deg) {
  OrientationHistogram h;
  h.bin_width_deg = bin_width_deg;
  const int n90 = static_cast<int>(std::ceil(90.0 / bin_width_deg - 1e-9));
  h.angle_to_x.assign(n90, 0);
  h.xz_projection.assign(2 * n90, 0);
  const double deg = 180.0 / pi;
  for (const Quat& q : specimen.clumps.orientation) {
    const Vec3 a = q * Vec3::UnitX();
    const double to_x = std::acos(std::min(1.0, std::abs(a.x()))) * deg;
    ++h.angle_to_x[std::min(n90 - 1, static_cast<int>(to_x / bin_width_deg))];
    double proj = std::atan2(a.z(), a.x()) * deg;
    if (proj < 0.0)
      proj += 180.0;
    if (proj >= 180.0)
      proj -= 180.0;
    ++h.xz_projection[std::min(2 * n90 - 1, static_cast<int>(proj / bin_width_deg))];
  }
  return h;
}

} // namespace g0lab
