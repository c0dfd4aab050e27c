#include "g0lab/integrate/leapfrog.hpp"

#include "g0lab/contact/hertz_mindlin.hpp"

#include <algorithm>
#include <cmath>

namespace g0lab {

namespace {

// sin and cos of x, exact to double precision; the per-step angles are tiny, where the Taylor
// series is several times cheaper than libm (truncation error below x^11/11! < 1e-21).
inline void sin_cos(double x, double& s, double& c) {
  if (std::abs(x) < 0.05) {
    const double x2 = x * x;
    s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
    c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0))));
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Rotation about body axis k by the angle theta the body turns in h; the body-frame angular
// momentum turns by -theta about the same axis (its k component is unchanged).
inline void rotate_about_axis(Quat& q, Vec3& l, const Vec3& inertia, int k, double h) {
  const double half = 0.5 * l[k] / inertia[k] * h;
  if (half == 0.0) return;
  double s, c;
  sin_cos(half, s, c);
  Quat r(c, 0.0, 0.0, 0.0);
  r.coeffs()[k] = s; // coeffs() is (x, y, z, w)
  q = q * r;
  const double ct = c * c - s * s, st = 2.0 * s * c;
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double la = l[a], lb = l[b];
  l[a] = ct * la + st * lb;
  l[b] = ct * lb - st * la;
}

// A body with equal principal moments turns about its fixed angular velocity.
inline void rotate_isotropic(Quat& q, const Vec3& omega, double dt) {
  const double rate = omega.norm();
  if (rate == 0.0) return;
  double s, c;
  sin_cos(0.5 * rate * dt, s, c);
  const Vec3 v = (s / rate) * omega;
  q = Quat(c, v[0], v[1], v[2]) * q;
}

} // namespace

void rotate_free_body(Quat& orientation, Vec3& l_body, const Vec3& inertia, double dt) {
  rotate_about_axis(orientation, l_body, inertia, 0, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inertia, 1, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inertia, 2, dt);
  rotate_about_axis(orientation, l_body, inertia, 1, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inertia, 0, 0.5 * dt);
  orientation.normalize();
}

void advance_clumps(Specimen& specimen, double dt) {
  auto& c = specimen.clumps;
  const double alpha = specimen.material.local_damping;
  const bool locked = specimen.rotation_locked;
  const int n = static_cast<int>(c.size());
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n; ++k) {
    c.velocity[k] += local_damping(c.force[k], c.velocity[k], alpha) * (dt / c.mass[k]);
    c.position[k] += c.velocity[k] * dt;
    if (locked) {
      c.angular_velocity[k].setZero();
      continue;
    }
    const Vec3 torque = local_damping(c.torque[k], c.angular_velocity[k], alpha);
    const Vec3& inertia = c.inertia[k];
    if (inertia[0] == inertia[1] && inertia[1] == inertia[2]) {
      c.angular_velocity[k] += torque * (dt / inertia[0]);
      rotate_isotropic(c.orientation[k], c.angular_velocity[k], dt);
      c.orientation[k].normalize();
      continue;
    }
    const Mat3 rotation = c.orientation[k].toRotationMatrix();
    Vec3 l_body = c.inertia[k].cwiseProduct(rotation.transpose() * c.angular_velocity[k]) +
                  rotation.transpose() * torque * dt;
    rotate_free_body(c.orientation[k], l_body, c.inertia[k], dt);
    c.angular_velocity[k] = c.orientation[k] * l_body.cwiseQuotient(c.inertia[k]);
  }
  specimen.update_sphere_positions();
}

double rayleigh_time_step(const Specimen& specimen) {
  const auto& m = specimen.material;
  const double rmin = *std::min_element(specimen.spheres.radius.begin(), specimen.spheres.radius.end());
  return contact::rayleigh_time_step(rmin, m.density * m.density_scaling, m.shear_modulus,
                                     m.poisson_ratio);
}

} // namespace g0lab
