// Hertz-Mindlin contact law as small stateless functions (DESIGN.md section 2). The time
// stepper, the diagnostics and the linear-response solver all take kn and kt from here.
#pragma once

#include "g0lab/core/small_angle.hpp"
#include "g0lab/core/types.hpp"

#include <cmath>

namespace g0lab::contact {

struct NormalResponse {
  double force = 0.0;          // Fn = (4/3) E* sqrt(R*) delta^1.5, N
  double stiffness = 0.0;      // kn = dFn/d(delta) = 2 E* a, N/m
  double contact_radius = 0.0; // a = sqrt(R* delta), m
};

// Effective radius of two spheres; a wall is a half-space, so R* is the sphere's radius.
inline double effective_radius(double r1, double r2) {
  return r1 * r2 / (r1 + r2);
}

inline NormalResponse hertz_normal(double effective_young, double effective_radius,
                                   double overlap) {
  if (overlap <= 0.0)
    return {};
  const double a = std::sqrt(effective_radius * overlap);
  return {(4.0 / 3.0) * effective_young * a * overlap, 2.0 * effective_young * a, a};
}

// No-slip Mindlin tangential stiffness kt = 8 G* a.
inline double mindlin_stiffness(double effective_shear, double contact_radius) {
  return 8.0 * effective_shear * contact_radius;
}

// Carries the previous tangential force into the current tangent plane: the component along
// the new normal is removed with the magnitude kept (rotation of the normal), then the force is
// turned about the normal by the pair's mean spin over the step (twist).
inline Vec3 carry_shear(const Vec3& old_shear, const Vec3& normal, double twist_angle) {
  const double along = old_shear.dot(normal);
  Vec3 shear = old_shear - along * normal;
  const double tangential2 = shear.squaredNorm();
  if (tangential2 == 0.0)
    return Vec3::Zero();
  // Keep the magnitude: |old|^2 / |new|^2 = 1 + x, x = along^2 / |new|^2. The normal turns by
  // ~1e-5 rad per step, so x is tiny and the series (error 5x^4/128 < 4e-18 for x < 1e-4) spares
  // a square root per contact.
  const double x = along * along / tangential2;
  shear *= x < 1e-4 ? 1.0 + x * (0.5 - x * (0.125 - 0.0625 * x)) : std::sqrt(1.0 + x);
  if (twist_angle != 0.0) {
    double s, c;
    sin_cos(twist_angle, s, c);
    shear = c * shear + s * normal.cross(shear);
  }
  return shear;
}

struct ShearUpdate {
  Vec3 force;   // tangential force on body 1
  bool sliding; // true when the Coulomb cap is active
};

// Incremental Mindlin update Ft <- carry(Ft_old) - kt du_t, capped at mu Fn.
// `tangential_displacement` is body 1's displacement relative to body 2 at the contact point over
// the step, already projected on the tangent plane.
inline ShearUpdate mindlin_update(const Vec3& carried_shear, const Vec3& tangential_displacement,
                                  double kt, double friction, double normal_force) {
  Vec3 shear = carried_shear - kt * tangential_displacement;
  const double limit = friction * normal_force;
  const double norm2 = shear.squaredNorm();
  if (norm2 > limit * limit) {
    shear *= (norm2 > 0.0 ? limit / std::sqrt(norm2) : 0.0);
    return {shear, true};
  }
  return {shear, false};
}

// Rayleigh time step of a sphere: pi r sqrt(rho/G) / (0.1631 nu + 0.8766).
inline double rayleigh_time_step(double radius, double density, double shear_modulus,
                                 double poisson_ratio) {
  return pi * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

} // namespace g0lab::contact
