// Rigid-clump time integration: leapfrog (PFC-style central differences) for translation, and
// for rotation a kick of the world angular momentum followed by the symplectic splitting of
// free rigid-body motion into rotations about the principal axes (Dullweber, Leimkuhler and
// McLachlan 1997), which conserves |L| exactly and the energy of a free asymmetric body to
// second order without drift.
#pragma once

#include "g0lab/state/specimen.hpp"

namespace g0lab {

// Local non-viscous damping per degree of freedom: F_k - alpha |F_k| sign(v_k).
inline Vec3 local_damping(const Vec3& f, const Vec3& v, double alpha) {
  Vec3 d;
  for (int k = 0; k < 3; ++k) {
    const double s = v[k] > 0.0 ? 1.0 : (v[k] < 0.0 ? -1.0 : 0.0);
    d[k] = f[k] - alpha * std::abs(f[k]) * s;
  }
  return d;
}

// Free rotation of a body with principal inertia `inertia` over dt: updates the orientation and
// the body-frame angular momentum `l_body`.
void rotate_free_body(Quat& orientation, Vec3& l_body, const Vec3& inertia, double dt);

// One leapfrog step for every clump, from the forces and torques already in `specimen.clumps`:
// v(t+dt/2) = v(t-dt/2) + F_damped/m dt, x(t+dt) = x(t) + v dt; likewise for rotation unless
// rotation is locked. Subsphere world positions are refreshed afterwards.
void advance_clumps(Specimen& specimen, double dt);

// Rayleigh time step of the smallest subsphere at the scaled density; callers take a fraction.
double rayleigh_time_step(const Specimen& specimen);

} // namespace g0lab
