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
  // Per pair, staged by the caller: list entry, subspheres and clumps, the centre distance
  // vector d = x_j - x_i (periodic: x_j + h n - x_i, n the entry's image) with
  // dist2 = |d|^2 < (r_i + r_j)^2.
  int entry[capacity], i[capacity], j[capacity], a[capacity], b[capacity];
  int image[capacity]; // periodic only: the entry's PeriodicCell image code
  alignas(64) double d[3][capacity], dist2[capacity];
  // Results: the new shear force, force on clump a, the torques about each clump's centroid
  // (on a: arm1 x f; on b: -arm2 x f, stored as arm2 x f), sliding.
  alignas(64) double shear[3][capacity];
  alignas(64) double force[3][capacity], torque_a[3][capacity], torque_b[3][capacity];
  alignas(64) double sliding[capacity];     // 1 at the Coulomb cap
  alignas(64) double large_twist[capacity]; // 1 where the series below is not exact
  alignas(64) double touching[capacity];    // 0 where sqrt(dist2) rounded up to the reach
  // Periodic, on a full cell step only (ContactForces::full_cell_step): the pair's share of the
  // cell's servo stiffness, kn (n_k l_k)^2 (k = x, y, z), with l = arm1 - arm2 the branch from
  // clump a's centroid to the centroid of b's image. (The cell's stress comes from the clumps'
  // forces and the pairs across its faces: ContactForces::ThreadShares::add_crossing.)
  alignas(64) double cell_stiffness[3][capacity];
};

// The state resolve() reads for a batch's pairs, straight from the specimen and the list (no
// copy): indexed by the batch's subspheres, clumps and entries; a vector is three doubles.
struct PairSources {
  const double* radius;   // per subsphere
  const double* arm;      // per subsphere: centre minus its clump's centroid
  const double* velocity; // per clump
  const double* spin;     // per clump, world frame
  const double* shear;    // per list entry: the stored tangential force
  // Periodic only: per image code, the velocity h_rate n the image adds to its clump's.
  const double* image_velocity;
};

// `periodic`: the pairs' clump b is the image of batch.image, moving at v_b + h_rate n;
// `sphere_packing`: every subsphere is a clump's only, centred sphere and all have one radius,
// so that the arms are zero and the radii one number: 8 of a pair's 23 gathered loads fewer, the
// same bits; `cell_stiffness` (periodic): the pairs' cell_stiffness too. Template parameters, so
// that each law is the same instructions as without them.
template <bool periodic, bool sphere_packing = false, bool cell_stiffness = false>
inline void resolve(PairBatch& p, const PairLaw& law, const PairSources& from) {
  const int n = p.size;
  const double r0 = sphere_packing && n > 0 ? from.radius[p.i[0]] : 0.0; // the one radius
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const int i = 3 * p.i[k], j = 3 * p.j[k], a = 3 * p.a[k], b = 3 * p.b[k];
    const double ri = sphere_packing ? r0 : from.radius[p.i[k]];
    const double rj = sphere_packing ? r0 : from.radius[p.j[k]];
    const auto arm = [&](int s, int c) { return sphere_packing ? 0.0 : from.arm[s + c]; };
    // Geometry (sphere_pair_geometry).
    const double reach = ri + rj;
    const double dist = std::sqrt(p.dist2[k]);
    const double inv = 1.0 / dist;
    const double nx = p.d[0][k] * inv, ny = p.d[1][k] * inv, nz = p.d[2][k] * inv;
    const double overlap = reach - dist;
    p.touching[k] = overlap > 0.0 ? 1.0 : 0.0;
    const double radius = ri * rj / reach;
    const double lever_i = ri - 0.5 * overlap, lever_j = rj - 0.5 * overlap;
    const double a1x = arm(i, 0) + lever_i * nx, a1y = arm(i, 1) + lever_i * ny,
                 a1z = arm(i, 2) + lever_i * nz;
    const double a2x = arm(j, 0) - lever_j * nx, a2y = arm(j, 1) - lever_j * ny,
                 a2z = arm(j, 2) - lever_j * nz;
    // Hertz normal force and Mindlin stiffness.
    const double contact_radius = std::sqrt(radius * overlap);
    const double normal_force = (4.0 / 3.0) * law.effective_young * contact_radius * overlap;
    const double kt = 8.0 * law.effective_shear * contact_radius;
    // Relative displacement over the step at the contact point, and its tangential part.
    const double wax = from.spin[a], way = from.spin[a + 1], waz = from.spin[a + 2];
    const double wbx = from.spin[b], wby = from.spin[b + 1], wbz = from.spin[b + 2];
    double dvx = from.velocity[a] - from.velocity[b],
           dvy = from.velocity[a + 1] - from.velocity[b + 1],
           dvz = from.velocity[a + 2] - from.velocity[b + 2];
    if constexpr (periodic) {
      const int n = 3 * p.image[k];
      dvx -= from.image_velocity[n];
      dvy -= from.image_velocity[n + 1];
      dvz -= from.image_velocity[n + 2];
    }
    const double dux = (dvx + (way * a1z - waz * a1y) - (wby * a2z - wbz * a2y)) * law.dt;
    const double duy = (dvy + (waz * a1x - wax * a1z) - (wbz * a2x - wbx * a2z)) * law.dt;
    const double duz = (dvz + (wax * a1y - way * a1x) - (wbx * a2y - wby * a2x)) * law.dt;
    const double du_n = dux * nx + duy * ny + duz * nz;
    const double dtx = dux - du_n * nx, dty = duy - du_n * ny, dtz = duz - du_n * nz;
    const double twist = 0.5 * ((wax + wbx) * nx + (way + wby) * ny + (waz + wbz) * nz) * law.dt;
    // carry_shear: into the new tangent plane with the magnitude kept, then turned by twist.
    const int e = 3 * p.entry[k];
    const double s0x = from.shear[e], s0y = from.shear[e + 1], s0z = from.shear[e + 2];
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
    if constexpr (periodic && cell_stiffness) {
      const double lx = a1x - a2x, ly = a1y - a2y, lz = a1z - a2z;
      const double kn = 2.0 * law.effective_young * contact_radius;
      p.cell_stiffness[0][k] = kn * (nx * lx) * (nx * lx);
      p.cell_stiffness[1][k] = kn * (ny * ly) * (ny * ly);
      p.cell_stiffness[2][k] = kn * (nz * lz) * (nz * lz);
    }
  }
}

} // namespace g0lab::contact
