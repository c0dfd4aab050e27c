// Rigid-clump time integration: leapfrog (PFC-style central differences) for translation, and
// for rotation a kick of the world angular momentum followed by the symplectic splitting of
// free rigid-body motion into rotations about the principal axes (Dullweber, Leimkuhler and
// McLachlan 1997), which conserves |L| exactly and the energy of a free asymmetric body to
// second order without drift. Axisymmetric bodies (every elongated protocol clump) take the
// exact free motion instead, which also costs two rotations rather than five.
#pragma once

#include "g0lab/core/parallel.hpp"
#include "g0lab/state/specimen.hpp"

namespace g0lab {

// Local non-viscous damping per degree of freedom: F_k - alpha |C_k| sign(v_k), where C is the
// contact part of the force F (F without gravity). Without gravity C = F, the classic form;
// with it, free flight is not slowed (damping the weight would make a pour fall at 0.3 g).
// sign(v) with sign(0) = 0 as a zero test around copysign: compare-and-mask code without
// branches (in a resting packing the sign of v is a coin toss) and without the int-to-double
// conversions of a (v > 0) - (v < 0) form; 23 % faster on the kernel benchmark.
// One component, for the loops that run clumps in SIMD lanes.
inline double local_damping(double f, double contact, double v, double alpha) {
  const double push = alpha * std::abs(contact);
  return f - (v != 0.0 ? std::copysign(push, v) : 0.0);
}
inline Vec3 local_damping(const Vec3& f, const Vec3& contact, const Vec3& v, double alpha) {
  Vec3 out;
  for (int k = 0; k < 3; ++k)
    out[k] = local_damping(f[k], contact[k], v[k], alpha);
  return out;
}

// Free rotation over dt of a body with principal inertia 1 / inverse_inertia: updates the
// orientation and the body-frame angular momentum `l_body`. The quaternion stays unit to
// rounding; callers renormalise.
void rotate_free_body(Quat& orientation, Vec3& l_body, const Vec3& inverse_inertia, double dt);

// The body axis k of an axisymmetric inertia (the other two moments equal, k's different), or
// -1: spheres and asymmetric bodies.
int symmetry_axis(const Vec3& inertia);

// Exact free rotation over dt of an axisymmetric body with world angular momentum l_world
// (fixed): the body precesses about L at |L| / I_t and spins about its axis k at
// L_a (1/I_a - 1/I_t), so q <- exp(dt L / (2 I_t)) q exp(dt w_rel e_k / 2). `axis` is body axis
// k in the world frame before the step (column k of the rotation, which the caller has). Every
// elongated protocol clump is such a body; L_a is conserved by construction. The stepper runs
// this motion for runs of such clumps in SIMD lanes (leapfrog.cpp, turn_tops), which
// FreeRotation.AdvanceClumpsTurnsEveryTopAsTheScalarMotion holds to this function.
void rotate_symmetric_top(Quat& orientation, const Vec3& axis, const Vec3& l_world,
                          double axial_inverse, double transverse_inverse, int k, double dt);

// One leapfrog step for every clump, from the forces and torques already in `specimen.clumps`:
// v(t+dt/2) = v(t-dt/2) + F_damped/m dt, x(t+dt) = x(t) + v dt; likewise for rotation unless
// rotation is locked. Subsphere world positions are refreshed afterwards. Thread t advances
// the clumps of its share (equal shares by default). The translation of all clumps, and the
// rotation of each run of clumps that turn alike, run in SIMD lanes: 4000 AR 1.5 clumps from
// 0.30 to 0.09 ms per advance on one thread (BM_AdvanceClumps/2, AMD EPYC Zen 5).
void advance_clumps(Specimen& specimen, double dt, const TeamShares& shares = {});
// The same step for the clumps [first, last) alone, on the calling thread: for the time stepper,
// which runs it for each thread's own clumps in the parallel region of the forces.
void advance_clump_range(Specimen& specimen, double dt, int first, int last);

// Rayleigh time step of the smallest subsphere at the scaled density; callers take a fraction.
double rayleigh_time_step(const Specimen& specimen);

} // namespace g0lab
