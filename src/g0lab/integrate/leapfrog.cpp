#include "g0lab/integrate/leapfrog.hpp"

#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/core/small_angle.hpp"

#include <algorithm>
#include <cmath>

namespace g0lab {

namespace {

// Rotation about body axis k by the angle theta the body turns in h; the body-frame angular
// momentum turns by -theta about the same axis (its k component is unchanged).
inline void rotate_about_axis(Quat& q, Vec3& l, const Vec3& inverse_inertia, int k, double h) {
  const double half = 0.5 * l[k] * inverse_inertia[k] * h;
  if (half == 0.0)
    return;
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

// A body with equal principal moments turns about its fixed angular velocity: q <- exp(w dt/2) q.
inline void rotate_isotropic(Quat& q, const Vec3& omega, double dt) {
  const double x2 = 0.25 * dt * dt * omega.squaredNorm(); // (half angle)^2
  if (x2 == 0.0)
    return;
  double sinc, c;
  sinc_cos_from_square(x2, sinc, c);
  const Vec3 v = (0.5 * dt * sinc) * omega;
  q = Quat(c, v[0], v[1], v[2]) * q;
}

} // namespace

int symmetry_axis(const Vec3& inertia) {
  for (int k = 0; k < 3; ++k)
    if (inertia[(k + 1) % 3] == inertia[(k + 2) % 3] && inertia[k] != inertia[(k + 1) % 3])
      return k;
  return -1;
}

void rotate_symmetric_top(Quat& orientation, const Vec3& axis, const Vec3& l_world,
                          double axial_inverse, double transverse_inverse, int k, double dt) {
  // Precession about the fixed L at |L| / I_t, as rotate_isotropic about omega = L / I_t.
  const Vec3 half_precession = (0.5 * dt * transverse_inverse) * l_world;
  double sinc, c;
  sinc_cos_from_square(half_precession.squaredNorm(), sinc, c);
  const Vec3 v = sinc * half_precession;
  // Spin about the body axis at L_a (1/I_a - 1/I_t), relative to the precessing frame.
  double s_spin, c_spin;
  sin_cos(0.5 * dt * l_world.dot(axis) * (axial_inverse - transverse_inverse), s_spin, c_spin);
  Quat spin(c_spin, 0.0, 0.0, 0.0);
  spin.coeffs()[k] = s_spin;
  orientation = Quat(c, v[0], v[1], v[2]) * orientation * spin;
}

void rotate_free_body(Quat& orientation, Vec3& l_body, const Vec3& inverse_inertia, double dt) {
  rotate_about_axis(orientation, l_body, inverse_inertia, 0, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inverse_inertia, 1, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inverse_inertia, 2, dt);
  rotate_about_axis(orientation, l_body, inverse_inertia, 1, 0.5 * dt);
  rotate_about_axis(orientation, l_body, inverse_inertia, 0, 0.5 * dt);
}

void advance_clumps(Specimen& specimen, double dt, const TeamShares& shares) {
  const int n = static_cast<int>(specimen.clumps.size());
#pragma omp parallel
  {
    const auto [first, last] = shares.mine(n);
    advance_clump_range(specimen, dt, first, last);
  }
}

void advance_clump_range(Specimen& specimen, double dt, int first, int last) {
  auto& c = specimen.clumps;
  const double alpha = specimen.material.local_damping;
  const bool locked = specimen.rotation_locked;
  const Vec3 gravity = specimen.gravity;
  // Cost per clump: ~60 flops for translation and damping, one sincos-free rotation for
  // spheres or two axis rotations for axisymmetric clumps, then its subspheres are placed
  // (fused so each clump's pose is read once).
  for (int k = first; k < last; ++k) {
    // The new pose is built in registers and stored once: reading back a just-stored Vec3
    // (for the subsphere placement) would stall on store forwarding.
    const Vec3 force = c.force[k];
    const Vec3 velocity =
        c.velocity[k] + local_damping(force, force - c.mass[k] * gravity, c.velocity[k], alpha) *
                            (dt * c.inverse_mass[k]);
    const Vec3 position = c.position[k] + velocity * dt;
    c.velocity[k] = velocity;
    c.position[k] = position;
    if (locked) {
      c.angular_velocity[k].setZero();
    } else {
      const Vec3 torque = local_damping(c.torque[k], c.torque[k], c.angular_velocity[k], alpha);
      const Vec3& inertia = c.inertia[k];
      const Vec3& inverse_inertia = c.inverse_inertia[k];
      if (inertia[0] == inertia[1] && inertia[1] == inertia[2]) {
        c.angular_velocity[k] += torque * (dt * inverse_inertia[0]);
        if (c.is_sphere[k]) { // spin without orientation: see ClumpArrays::is_sphere
          specimen.spheres.position[c.first_sphere[k]] = position;
          continue;
        }
        rotate_isotropic(c.orientation[k], c.angular_velocity[k], dt);
      } else if (const int axis = symmetry_axis(inertia); axis >= 0) {
        // Exact free motion of an axisymmetric body: two rotations, not five.
        const double axial_inverse = inverse_inertia[axis];
        const double transverse_inverse = inverse_inertia[(axis + 1) % 3];
        const Vec3 w = c.angular_velocity[k];
        const Vec3 old_axis = c.orientation[k].toRotationMatrix().col(axis);
        const double w_axial = w.dot(old_axis);
        // L = I_t w + (I_a - I_t) (w . n) n, then the torque's kick.
        const Vec3 l_world = (w + (transverse_inverse / axial_inverse - 1.0) * w_axial * old_axis) /
                                 transverse_inverse +
                             torque * dt;
        rotate_symmetric_top(c.orientation[k], old_axis, l_world, axial_inverse, transverse_inverse,
                             axis, dt);
        const Vec3 new_axis = c.orientation[k].toRotationMatrix().col(axis);
        c.angular_velocity[k] =
            transverse_inverse * l_world +
            (l_world.dot(new_axis) * (axial_inverse - transverse_inverse)) * new_axis;
      } else {
        const Mat3 rotation = c.orientation[k].toRotationMatrix();
        Vec3 l_body = inertia.cwiseProduct(rotation.transpose() * c.angular_velocity[k]) +
                      rotation.transpose() * torque * dt;
        rotate_free_body(c.orientation[k], l_body, inverse_inertia, dt);
        c.angular_velocity[k] = c.orientation[k] * l_body.cwiseProduct(inverse_inertia);
      }
      // First-order renormalisation: the rotations are unit to rounding, so this suffices.
      Quat& q = c.orientation[k];
      q.coeffs() *= 0.5 * (3.0 - q.squaredNorm());
    }
    specimen.place_spheres(k);
  }
}

double rayleigh_time_step(const Specimen& specimen) {
  const auto& m = specimen.material;
  const double rmin =
      *std::min_element(specimen.spheres.radius.begin(), specimen.spheres.radius.end());
  return contact::rayleigh_time_step(rmin, m.density * m.density_scaling, m.shear_modulus,
                                     m.poisson_ratio);
}

} // namespace g0lab
