// The subsphere-pair contact law of the time stepper for a batch of touching pairs at once,
// laid out as one array per component so that the arithmetic runs in SIMD lanes, several
// pairs per instruction. It is the law of contact_geometry.hpp and hertz_mindlin.hpp written
// for lanes (branches become selects); ContactForces.BatchedPairLawMatchesTheScalarLawPairByPair
// holds it to those scalar functions.
#pragma once

#include "g0lab/core/types.hpp"

#include <cmath>

namespace g0lab::contact {

struct PairLaw {
  double effective_young, effective_shear, friction, dt;
};

struct PairBatch {
  static constexpr int capacity = 64;
  int size = 0;
  // Per pair, gathered by the caller: list entry and clumps, the centre distance vector
  // d = x_j - x_i with dist2 = |d|^2 < (r_i + r_j)^2, radii, the arms of the subsphere
  // centres, the clumps' velocity difference v_a - v_b and spins, the stored shear force.
  int entry[capacity], i[capacity], j[capacity], a[capacity], b[capacity];
  alignas(64) double d[3][capacity], dist2[capacity], ri[capacity], rj[capacity];
  alignas(64) double arm_i[3][capacity], arm_j[3][capacity];
  alignas(64) double dv[3][capacity], wa[3][capacity], wb[3][capacity];
  alignas(64) double shear[3][capacity];
  // Results: the new shear force (in `shear`), force on clump a, the torques about each
  // clump's centroid (on a: arm1 x f; on b: -arm2 x f, stored as arm2 x f), |f|, sliding.
  alignas(64) double force[3][capacity], torque_a[3][capacity], torque_b[3][capacity];
  alignas(64) double magnitude[capacity];
  alignas(64) double sliding[capacity];     // 1 at the Coulomb cap
  alignas(64) double large_twist[capacity]; // 1 where the series below is not exact
  alignas(64) double touching[capacity];    // 0 where sqrt(dist2) rounded up to the reach
};

inline void resolve(PairBatch& p, const PairLaw& law) {
  const int n = p.size;
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    // Geometry (sphere_pair_geometry).
    const double reach = p.ri[k] + p.rj[k];
    const double dist = std::sqrt(p.dist2[k]);
    const double inv = 1.0 / dist;
    const double nx = p.d[0][k] * inv, ny = p.d[1][k] * inv, nz = p.d[2][k] * inv;
    const double overlap = reach - dist;
    p.touching[k] = overlap > 0.0 ? 1.0 : 0.0;
    const double radius = p.ri[k] * p.rj[k] / reach;
    const double lever_i = p.ri[k] - 0.5 * overlap, lever_j = p.rj[k] - 0.5 * overlap;
    const double a1x = p.arm_i[0][k] + lever_i * nx, a1y = p.arm_i[1][k] + lever_i * ny,
                 a1z = p.arm_i[2][k] + lever_i * nz;
    const double a2x = p.arm_j[0][k] - lever_j * nx, a2y = p.arm_j[1][k] - lever_j * ny,
                 a2z = p.arm_j[2][k] - lever_j * nz;
    // Hertz normal force and Mindlin stiffness.
    const double contact_radius = std::sqrt(radius * overlap);
    const double normal_force = (4.0 / 3.0) * law.effective_young * contact_radius * overlap;
    const double kt = 8.0 * law.effective_shear * contact_radius;
    // Relative displacement over the step at the contact point, and its tangential part.
    const double wax = p.wa[0][k], way = p.wa[1][k], waz = p.wa[2][k];
    const double wbx = p.wb[0][k], wby = p.wb[1][k], wbz = p.wb[2][k];
    const double dux = (p.dv[0][k] + (way * a1z - waz * a1y) - (wby * a2z - wbz * a2y)) * law.dt;
    const double duy = (p.dv[1][k] + (waz * a1x - wax * a1z) - (wbz * a2x - wbx * a2z)) * law.dt;
    const double duz = (p.dv[2][k] + (wax * a1y - way * a1x) - (wbx * a2y - wby * a2x)) * law.dt;
    const double du_n = dux * nx + duy * ny + duz * nz;
    const double dtx = dux - du_n * nx, dty = duy - du_n * ny, dtz = duz - du_n * nz;
    const double twist = 0.5 * ((wax + wbx) * nx + (way + wby) * ny + (waz + wbz) * nz) * law.dt;
    // carry_shear: into the new tangent plane with the magnitude kept, then turned by twist.
    const double s0x = p.shear[0][k], s0y = p.shear[1][k], s0z = p.shear[2][k];
    const double along = s0x * nx + s0y * ny + s0z * nz;
    double sx = s0x - along * nx, sy = s0y - along * ny, sz = s0z - along * nz;
    const double tangential2 = sx * sx + sy * sy + sz * sz;
    const double x = tangential2 > 0.0 ? along * along / tangential2 : 0.0;
    const double keep = x < 1e-4 ? 1.0 + x * (0.5 - x * (0.125 - 0.0625 * x)) : std::sqrt(1.0 + x);
    sx *= keep;
    sy *= keep;
    sz *= keep;
    const double t2 = twist * twist;
    p.large_twist[k] = t2 < 0.0025 ? 0.0 : 1.0;
    constexpr double s3 = 1.0 / 6, s5 = 1.0 / 120, s7 = 1.0 / 5040, s9 = 1.0 / 362880;
    constexpr double c2 = 0.5, c4 = 1.0 / 24, c6 = 1.0 / 720, c8 = 1.0 / 40320, c10 = 1.0 / 3628800;
    const double sine = twist * (1.0 - t2 * (s3 - t2 * (s5 - t2 * (s7 - t2 * s9))));
    const double cosine = 1.0 - t2 * (c2 - t2 * (c4 - t2 * (c6 - t2 * (c8 - t2 * c10))));
    const double rx = cosine * sx + sine * (ny * sz - nz * sy);
    const double ry = cosine * sy + sine * (nz * sx - nx * sz);
    const double rz = cosine * sz + sine * (nx * sy - ny * sx);
    // mindlin_update: elastic trial, capped at mu Fn.
    double fx = rx - kt * dtx, fy = ry - kt * dty, fz = rz - kt * dtz;
    const double limit = law.friction * normal_force;
    const double norm2 = fx * fx + fy * fy + fz * fz;
    const bool slides = norm2 > limit * limit;
    const double cap = slides ? (norm2 > 0.0 ? limit / std::sqrt(norm2) : 0.0) : 1.0;
    fx *= cap;
    fy *= cap;
    fz *= cap;
    p.shear[0][k] = fx;
    p.shear[1][k] = fy;
    p.shear[2][k] = fz;
    p.sliding[k] = slides ? 1.0 : 0.0;
    // Force on clump a and the torques.
    const double Fx = fx - normal_force * nx, Fy = fy - normal_force * ny,
                 Fz = fz - normal_force * nz;
    p.force[0][k] = Fx;
    p.force[1][k] = Fy;
    p.force[2][k] = Fz;
    p.torque_a[0][k] = a1y * Fz - a1z * Fy;
    p.torque_a[1][k] = a1z * Fx - a1x * Fz;
    p.torque_a[2][k] = a1x * Fy - a1y * Fx;
    p.torque_b[0][k] = a2y * Fz - a2z * Fy;
    p.torque_b[1][k] = a2z * Fx - a2x * Fz;
    p.torque_b[2][k] = a2x * Fy - a2y * Fx;
    p.magnitude[k] = std::sqrt(Fx * Fx + Fy * Fy + Fz * Fz);
  }
}

} // namespace g0lab::contact
