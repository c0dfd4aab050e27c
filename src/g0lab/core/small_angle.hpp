// sin and cos of the tiny angles a time step turns through. For |x| < 0.05 the Taylor series
// (multiplications only: a division per term would cost more than libm) is exact to double
// precision, truncation below x^10/10! < 3e-20; larger angles go to libm.
#pragma once

#include <cmath>

namespace g0lab {

// sin(x)/x and cos(x) from x^2, so callers that have |v|^2 need no square root.
inline void sinc_cos_from_square(double x2, double& sinc, double& cos) {
  if (x2 < 0.0025) {
    constexpr double s3 = 1.0 / 6, s5 = 1.0 / 120, s7 = 1.0 / 5040, s9 = 1.0 / 362880;
    constexpr double c2 = 0.5, c4 = 1.0 / 24, c6 = 1.0 / 720, c8 = 1.0 / 40320, c10 = 1.0 / 3628800;
    sinc = 1.0 - x2 * (s3 - x2 * (s5 - x2 * (s7 - x2 * s9)));
    cos = 1.0 - x2 * (c2 - x2 * (c4 - x2 * (c6 - x2 * (c8 - x2 * c10))));
  } else {
    const double x = std::sqrt(x2);
    sinc = std::sin(x) / x;
    cos = std::cos(x);
  }
}

inline void sin_cos(double x, double& sin, double& cos) {
  double sinc;
  sinc_cos_from_square(x * x, sinc, cos);
  sin = x * sinc;
}

} // namespace g0lab
