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

namespace {

// A vector array as its doubles, for loops that run clumps in SIMD lanes (x, y, z of item k at
// 3k, 3k + 1, 3k + 2; a quaternion's x, y, z, w at 4k .. 4k + 3).
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double));
double* doubles(std::vector<Vec3>& v) {
  return reinterpret_cast<double*>(v.data());
}
double* doubles(std::vector<Quat>& q) {
  return reinterpret_cast<double*>(q.data());
}

// How a clump turns: as a symmetric top about body axis 0, 1 or 2, as a centred sphere (spin
// without orientation, ClumpArrays::is_sphere), or as any other body.
enum Turning : int { top_x = 0, top_y = 1, top_z = 2, spinning_sphere = 3, general_body = 4 };

int turning(const ClumpArrays& c, int k) {
  if (c.is_sphere[k])
    return spinning_sphere;
  const Vec3& inertia = c.inertia[k];
  if (inertia[0] == inertia[1] && inertia[1] == inertia[2])
    return general_body;
  const int axis = symmetry_axis(inertia);
  return axis >= 0 ? axis : general_body;
}

// Column `axis` of the rotation of the unit quaternion (x, y, z, w) (Eigen's toRotationMatrix).
template <int axis>
inline void rotation_column(double x, double y, double z, double w, double& c0, double& c1,
                            double& c2) {
  const double tx = 2 * x, ty = 2 * y, tz = 2 * z;
  if constexpr (axis == 0) {
    c0 = 1 - (ty * y + tz * z);
    c1 = ty * x + tz * w;
    c2 = tz * x - ty * w;
  } else if constexpr (axis == 1) {
    c0 = ty * x - tz * w;
    c1 = 1 - (tx * x + tz * z);
    c2 = tz * y + tx * w;
  } else {
    c0 = tz * x + ty * w;
    c1 = tz * y - tx * w;
    c2 = 1 - (tx * x + ty * y);
  }
}

// Per-thread scratch of the symmetric tops' pass (kept: no allocation per step).
struct TopScratch {
  std::vector<double> l_world, precession2, spin, sinc, cosine, spin_sin, spin_cos;
  void resize(int n) {
    l_world.resize(3 * n);
    for (auto* v : {&precession2, &spin, &sinc, &cosine, &spin_sin, &spin_cos})
      v->resize(n);
  }
};

// The exact free motion of symmetric tops about body axis `axis` (rotate_symmetric_top) for the
// clumps [first, last), in three passes so that the two with the arithmetic run in SIMD lanes:
// the angular momentum after the torque's kick and the two angles; their sines and cosines
// (sinc_cos_from_square's branch, scalar); the rotations and the new angular velocity.
template <int axis> void turn_tops(ClumpArrays& c, double dt, double alpha, int first, int last) {
  constexpr int other = (axis + 1) % 3;
  thread_local TopScratch scratch;
  const int n = last - first;
  scratch.resize(n);
  double* __restrict l = scratch.l_world.data();
  double* __restrict p2 = scratch.precession2.data();
  double* __restrict spin = scratch.spin.data();
  double* __restrict w = doubles(c.angular_velocity) + 3 * first;
  double* __restrict q = doubles(c.orientation) + 4 * first;
  const double* __restrict torque = doubles(c.torque) + 3 * first;
  const double* __restrict inverse = doubles(c.inverse_inertia) + 3 * first;
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const double ai = inverse[3 * k + axis], ti = inverse[3 * k + other];
    double n0, n1, n2;
    rotation_column<axis>(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3], n0, n1, n2);
    const double w0 = w[3 * k], w1 = w[3 * k + 1], w2 = w[3 * k + 2];
    const double w_axial = w0 * n0 + w1 * n1 + w2 * n2;
    // L = I_t w + (I_a - I_t) (w . n) n, then the torque's kick.
    const double along = (ti / ai - 1.0) * w_axial;
    double lw[3];
    const double wk[3] = {w0, w1, w2}, nk[3] = {n0, n1, n2};
    for (int d = 0; d < 3; ++d) {
      const double t = local_damping(torque[3 * k + d], torque[3 * k + d], wk[d], alpha);
      lw[d] = (wk[d] + along * nk[d]) / ti + t * dt;
      l[3 * k + d] = lw[d];
    }
    const double h = 0.5 * dt * ti;
    p2[k] = h * h * (lw[0] * lw[0] + lw[1] * lw[1] + lw[2] * lw[2]);
    spin[k] = 0.5 * dt * (lw[0] * n0 + lw[1] * n1 + lw[2] * n2) * (ai - ti);
  }
  for (int k = 0; k < n; ++k) {
    sinc_cos_from_square(p2[k], scratch.sinc[k], scratch.cosine[k]);
    sin_cos(spin[k], scratch.spin_sin[k], scratch.spin_cos[k]);
  }
  const double* __restrict sinc = scratch.sinc.data();
  const double* __restrict cosine = scratch.cosine.data();
  const double* __restrict ss = scratch.spin_sin.data();
  const double* __restrict cs = scratch.spin_cos.data();
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const double ai = inverse[3 * k + axis], ti = inverse[3 * k + other];
    // Precession exp(dt L / (2 I_t)) times q, then the spin about the body axis.
    const double v = sinc[k] * 0.5 * dt * ti;
    const double vx = v * l[3 * k], vy = v * l[3 * k + 1], vz = v * l[3 * k + 2], vw = cosine[k];
    const double x = q[4 * k], y = q[4 * k + 1], z = q[4 * k + 2], qw = q[4 * k + 3];
    const double px = vw * x + vx * qw + vy * z - vz * y;
    const double py = vw * y + vy * qw + vz * x - vx * z;
    const double pz = vw * z + vz * qw + vx * y - vy * x;
    const double pw = vw * qw - vx * x - vy * y - vz * z;
    double s[3] = {0.0, 0.0, 0.0};
    s[axis] = ss[k];
    const double sw = cs[k];
    double rx = pw * s[0] + px * sw + py * s[2] - pz * s[1];
    double ry = pw * s[1] + py * sw + pz * s[0] - px * s[2];
    double rz = pw * s[2] + pz * sw + px * s[1] - py * s[0];
    double rw = pw * sw - px * s[0] - py * s[1] - pz * s[2];
    double n0, n1, n2;
    rotation_column<axis>(rx, ry, rz, rw, n0, n1, n2);
    const double l0 = l[3 * k], l1 = l[3 * k + 1], l2 = l[3 * k + 2];
    const double axial = (l0 * n0 + l1 * n1 + l2 * n2) * (ai - ti);
    w[3 * k] = ti * l0 + axial * n0;
    w[3 * k + 1] = ti * l1 + axial * n1;
    w[3 * k + 2] = ti * l2 + axial * n2;
    // First-order renormalisation: the rotations are unit to rounding, so this suffices.
    const double renorm = 0.5 * (3.0 - (rx * rx + ry * ry + rz * rz + rw * rw));
    q[4 * k] = rx * renorm;
    q[4 * k + 1] = ry * renorm;
    q[4 * k + 2] = rz * renorm;
    q[4 * k + 3] = rw * renorm;
  }
}

// Spin of centred spheres: no orientation to turn.
void spin_spheres(ClumpArrays& c, double dt, double alpha, int first, int last) {
  double* __restrict w = doubles(c.angular_velocity);
  const double* __restrict torque = doubles(c.torque);
  const double* __restrict inverse = doubles(c.inverse_inertia);
#pragma omp simd
  for (int k = first; k < last; ++k)
    for (int d = 0; d < 3; ++d)
      w[3 * k + d] += local_damping(torque[3 * k + d], torque[3 * k + d], w[3 * k + d], alpha) *
                      (dt * inverse[3 * k]);
}

// Any other body: an isotropic clump turns about its fixed angular velocity, an asymmetric one
// by the symplectic splitting (rotate_free_body).
void turn_general_body(ClumpArrays& c, double dt, double alpha, int k) {
  const Vec3 torque = local_damping(c.torque[k], c.torque[k], c.angular_velocity[k], alpha);
  const Vec3& inertia = c.inertia[k];
  const Vec3& inverse_inertia = c.inverse_inertia[k];
  if (inertia[0] == inertia[1] && inertia[1] == inertia[2]) {
    c.angular_velocity[k] += torque * (dt * inverse_inertia[0]);
    rotate_isotropic(c.orientation[k], c.angular_velocity[k], dt);
  } else {
    const Mat3 rotation = c.orientation[k].toRotationMatrix();
    Vec3 l_body = inertia.cwiseProduct(rotation.transpose() * c.angular_velocity[k]) +
                  rotation.transpose() * torque * dt;
    rotate_free_body(c.orientation[k], l_body, inverse_inertia, dt);
    c.angular_velocity[k] = c.orientation[k] * l_body.cwiseProduct(inverse_inertia);
  }
  Quat& q = c.orientation[k];
  q.coeffs() *= 0.5 * (3.0 - q.squaredNorm());
}

// Translation of the clumps [first, last) in SIMD lanes: the damped force (its contact part
// without the weight) kicks the velocity, the velocity moves the centroid. In a periodic cell
// the damping brakes the velocity relative to the cell's flow, L (x - origin): a packing that
// deforms with its cell is not slowed.
template <bool periodic> void translate(Specimen& specimen, double dt, int first, int last) {
  auto& c = specimen.clumps;
  const double alpha = specimen.material.local_damping;
  const Vec3 gravity = specimen.gravity;
  Mat3 flow = Mat3::Zero();
  Vec3 origin = Vec3::Zero();
  if constexpr (periodic) {
    flow = specimen.cell->velocity_gradient();
    origin = specimen.cell->origin;
  }
  double* __restrict x = doubles(c.position);
  double* __restrict v = doubles(c.velocity);
  const double* __restrict f = doubles(c.force);
  const double* __restrict mass = c.mass.data();
  const double* __restrict inverse_mass = c.inverse_mass.data();
#pragma omp simd
  for (int k = first; k < last; ++k) {
    double relative[3]; // the velocity the damping sees
    for (int d = 0; d < 3; ++d) {
      relative[d] = v[3 * k + d];
      if constexpr (periodic)
        for (int e = 0; e < 3; ++e)
          relative[d] -= flow(d, e) * (x[3 * k + e] - origin[e]);
    }
    for (int d = 0; d < 3; ++d) {
      const double force = f[3 * k + d];
      const double velocity =
          v[3 * k + d] + local_damping(force, force - mass[k] * gravity[d], relative[d], alpha) *
                             (dt * inverse_mass[k]);
      v[3 * k + d] = velocity;
      x[3 * k + d] += velocity * dt;
    }
  }
}

} // namespace

void advance_clump_range(Specimen& specimen, double dt, int first, int last) {
  auto& c = specimen.clumps;
  const double alpha = specimen.material.local_damping;
  if (specimen.cell)
    translate<true>(specimen, dt, first, last);
  else
    translate<false>(specimen, dt, first, last);
  // Rotation, by runs of clumps that turn alike (a protocol specimen is one run).
  if (specimen.rotation_locked) {
    std::fill(c.angular_velocity.begin() + first, c.angular_velocity.begin() + last, Vec3::Zero());
  } else {
    for (int begin = first; begin < last;) {
      const int kind = turning(c, begin);
      int end = begin + 1;
      while (end < last && turning(c, end) == kind)
        ++end;
      switch (kind) {
      case top_x:
        turn_tops<0>(c, dt, alpha, begin, end);
        break;
      case top_y:
        turn_tops<1>(c, dt, alpha, begin, end);
        break;
      case top_z:
        turn_tops<2>(c, dt, alpha, begin, end);
        break;
      case spinning_sphere:
        spin_spheres(c, dt, alpha, begin, end);
        break;
      default:
        for (int k = begin; k < end; ++k)
          turn_general_body(c, dt, alpha, k);
      }
      begin = end;
    }
  }
  for (int k = first; k < last; ++k)
    specimen.place_spheres(k);
}

double rayleigh_time_step(const Specimen& specimen) {
  const auto& m = specimen.material;
  const double rmin =
      *std::min_element(specimen.spheres.radius.begin(), specimen.spheres.radius.end());
  return contact::rayleigh_time_step(rmin, m.density * m.density_scaling, m.shear_modulus,
                                     m.poisson_ratio);
}

} // namespace g0lab
