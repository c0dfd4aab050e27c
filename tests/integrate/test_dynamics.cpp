// Time integration against analytical answers: a head-on Hertz collision and free rotation of
// an asymmetric rigid body.
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/integrate/leapfrog.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <gtest/gtest.h>

#include <random>

namespace g0lab {
namespace {

double kinetic_energy(const Specimen& s) {
  double e = 0.0;
  for (std::size_t c = 0; c < s.clumps.size(); ++c) {
    e += 0.5 * s.clumps.mass[c] * s.clumps.velocity[c].squaredNorm();
    const Vec3 wb = s.clumps.orientation[c].conjugate() * s.clumps.angular_velocity[c];
    e += 0.5 * wb.dot(s.clumps.inertia[c].cwiseProduct(wb));
  }
  return e;
}

TEST(Collision, HeadOnHertzConservesEnergyAndLastsTheHertzTime) {
  const double r = 1e-3, v = 0.1; // approach speed
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, r));
  s.box = WallBox::cube(Vec3::Constant(-1.0), Vec3::Constant(1.0));
  for (auto& w : s.box.walls)
    w.active = false;
  s.material.local_damping = 0.0;
  s.add_clump(0, Vec3(-r - 1e-6, 0, 0), Quat::Identity());
  s.add_clump(0, Vec3(r + 1e-6, 0, 0), Quat::Identity());
  s.clumps.velocity[0] = Vec3(v / 2, 0, 0);
  s.clumps.velocity[1] = Vec3(-v / 2, 0, 0);
  // Hertz: m* d'' = -k d^1.5 with k = (4/3) E* sqrt(R*), m* = m/2. Maximum overlap
  // (5 m* v^2 / 4k)^(2/5); duration 2 (d_max/v) int_0^1 (1 - x^2.5)^(-1/2) dx, the integral
  // being (2/5) B(2/5, 1/2).
  const double m_star = s.clumps.mass[0] / 2;
  const double k = 4.0 / 3.0 * s.material.effective_young() * std::sqrt(r / 2);
  const double d_max = std::pow(5.0 * m_star * v * v / (4.0 * k), 0.4);
  const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double t_contact = 2.0 * d_max / v * 0.4 * beta;
  const double dt = t_contact / 4000;
  const double e0 = kinetic_energy(s);
  Simulation sim(s, 1e-4, dt);
  int in_contact = 0;
  for (int step = 0; step < 20000; ++step) {
    sim.step();
    in_contact += sim.stats().contacts;
  }
  EXPECT_NEAR(in_contact * dt, t_contact, 0.01 * t_contact);
  EXPECT_NEAR(kinetic_energy(s), e0, 1e-6 * e0);
  EXPECT_NEAR(s.clumps.velocity[0].x(), -v / 2, 1e-6 * v);
}

// Euler's equations of free rotation, body frame, integrated by RK4 with a tiny step.
Vec3 euler_rk4(Vec3 l, const Vec3& inertia, double t, int steps) {
  const auto rate = [&](const Vec3& m) { return Vec3(m.cross(m.cwiseQuotient(inertia))); };
  const double h = t / steps;
  for (int k = 0; k < steps; ++k) {
    const Vec3 k1 = rate(l), k2 = rate(l + 0.5 * h * k1), k3 = rate(l + 0.5 * h * k2),
               k4 = rate(l + h * k3);
    l += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return l;
}

TEST(FreeRotation, AsymmetricBodyConservesMomentumAndEnergyAndFollowsEuler) {
  const Vec3 inertia(1.0, 2.0, 3.0);
  const Vec3 l0(0.3, 2.0, 0.5); // near the unstable middle axis: a demanding case
  Quat q = Quat::Identity();
  Vec3 l = l0;
  const auto energy = [&](const Vec3& m) {
    return 0.5 * m.cwiseProduct(m).cwiseQuotient(inertia).sum();
  };
  const double e0 = energy(l0), dt = 1e-3;
  const int steps = 20000; // ~ 13 periods of the body's tumbling
  double worst_energy = 0.0;
  for (int k = 0; k < steps; ++k) {
    rotate_free_body(q, l, inertia.cwiseInverse(), dt);
    q.normalize();
    worst_energy = std::max(worst_energy, std::abs(energy(l) - e0) / e0);
    EXPECT_NEAR((q * l - l0).norm(), 0.0, 1e-11) << "world angular momentum at step " << k;
    if (HasFailure())
      break;
  }
  // Second-order splitting: energy error O(dt^2) with no drift.
  EXPECT_LT(worst_energy, 1e-5);
  const Vec3 reference = euler_rk4(l0, inertia, steps * dt, 200000);
  EXPECT_LT((l - reference).norm() / l0.norm(), 1e-3);
}

// The orientation of a torque-free body from the kinematics q' = (0, w) q / 2 with
// w = R I^-1 R^T L, by RK4 with a tiny step: a reference independent of the splitting.
Quat free_orientation_rk4(Quat q, const Vec3& l_world, const Vec3& inertia, double t, int steps) {
  using Vec4 = Eigen::Vector4d;
  const auto rate = [&](const Vec4& c) {
    const Quat p = Quat(c).normalized();
    const Vec3 w = p * (p.conjugate() * l_world).cwiseQuotient(inertia);
    return Vec4(0.5 * (Quat(0.0, w[0], w[1], w[2]) * p).coeffs());
  };
  const double h = t / steps;
  Vec4 c = q.coeffs();
  for (int k = 0; k < steps; ++k) {
    const Vec4 k1 = rate(c), k2 = rate(c + 0.5 * h * k1), k3 = rate(c + 0.5 * h * k2),
               k4 = rate(c + h * k3);
    c += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    c.normalize();
  }
  return Quat(c);
}

TEST(FreeRotation, SymmetricTopPrecessesExactly) {
  // Axis k = 1 carries the distinct moment, so the index bookkeeping is tested off axis 0.
  const Vec3 inertia(2.0, 0.7, 2.0);
  ASSERT_EQ(symmetry_axis(inertia), 1);
  EXPECT_EQ(symmetry_axis(Vec3(1.0, 2.0, 3.0)), -1);
  EXPECT_EQ(symmetry_axis(Vec3::Constant(1.0)), -1);
  const Vec3 l_world(0.4, -1.1, 0.9);
  const Quat q0 = Quat(Eigen::AngleAxisd(0.8, Vec3(1.0, 2.0, -0.5).normalized()));
  const Vec3 inverse = inertia.cwiseInverse();
  const double dt = 1e-3;
  const int steps = 10000; // ~ 8 precession periods
  Quat q = q0;
  for (int k = 0; k < steps; ++k)
    rotate_symmetric_top(q, q.toRotationMatrix().col(1), l_world, inverse[1], inverse[0], 1, dt);
  const Quat reference = free_orientation_rk4(q0, l_world, inertia, steps * dt, 100000);
  // Exact motion: only rounding and the RK4 reference's O(h^4) error remain.
  EXPECT_LT(q.angularDistance(reference), 1e-9);
  // The splitting converges to the same motion at second order.
  Quat split = q0;
  Vec3 l_body = q0.conjugate() * l_world;
  for (int k = 0; k < steps; ++k)
    rotate_free_body(split, l_body, inverse, dt);
  EXPECT_LT(split.angularDistance(reference), 1e-6); // O(dt^2): 2.5e-7 here
  EXPECT_GT(split.angularDistance(reference), 1e-9); // the splitting is not exact
}

TEST(FreeRotation, AdvanceClumpsTumblesAClumpWithoutTorque) {
  Specimen s;
  s.templates.push_back(shape::protocol_template(2.5));
  s.add_clump(0, Vec3::Zero(), Quat::Identity());
  s.material.local_damping = 0.0;
  s.clumps.angular_velocity[0] = Vec3(5.0, 30.0, -10.0);
  const auto world_l = [&] {
    const Quat& q = s.clumps.orientation[0];
    const Vec3 wb = q.conjugate() * s.clumps.angular_velocity[0];
    return Vec3(q * s.clumps.inertia[0].cwiseProduct(wb));
  };
  const Vec3 l0 = world_l();
  const double e0 = kinetic_energy(s);
  for (int k = 0; k < 5000; ++k)
    advance_clumps(s, 1e-5);
  EXPECT_NEAR((world_l() - l0).norm() / l0.norm(), 0.0, 1e-10);
  EXPECT_NEAR(kinetic_energy(s), e0, 1e-6 * e0);
}

// 37 clumps in two runs of shapes (neither a multiple of a lane count), with random poses,
// velocities, spins, forces and torques, local damping and gravity.
Specimen tumbling_tops() {
  Specimen s;
  s.templates.push_back(shape::protocol_template(2.5));
  s.templates.push_back(shape::protocol_template(1.5));
  s.material.local_damping = 0.7;
  s.gravity = Vec3(0.0, 0.0, -9.81);
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  const auto vec = [&](double scale) {
    return Vec3(scale * normal(random), scale * normal(random), scale * normal(random));
  };
  for (int c = 0; c < 37; ++c) {
    s.add_clump(c < 23 ? 0 : 1, vec(1e-3),
                Quat(Eigen::AngleAxisd(3.0 * normal(random), vec(1.0).normalized())));
    s.clumps.velocity[c] = vec(0.1);
    s.clumps.angular_velocity[c] = vec(50.0);
    s.clumps.force[c] = vec(1e-4);
    s.clumps.torque[c] = vec(1e-9);
  }
  return s;
}

// The stepper turns runs of symmetric tops in SIMD lanes (and a run's last few clumps outside
// them); every clump must move as the scalar exact motion of rotate_symmetric_top does from
// L = I w + T dt (T and the force locally damped), and translate as the leapfrog kick and
// drift, whatever its lane.
TEST(FreeRotation, AdvanceClumpsTurnsEveryTopAsTheScalarMotion) {
  Specimen s = tumbling_tops();
  const int n = static_cast<int>(s.clumps.size());
  const Specimen before = s;
  const double dt = 1e-5;
  advance_clumps(s, dt);
  for (int c = 0; c < n; ++c) {
    const auto& b = before.clumps;
    const double alpha = s.material.local_damping;
    const Vec3 contact = b.force[c] - b.mass[c] * s.gravity;
    const Vec3 v = b.velocity[c] + local_damping(b.force[c], contact, b.velocity[c], alpha) *
                                       (dt * b.inverse_mass[c]);
    EXPECT_LT((s.clumps.velocity[c] - v).norm(), 1e-15 * v.norm()) << c;
    EXPECT_LT((s.clumps.position[c] - (b.position[c] + v * dt)).norm(), 1e-18) << c;
    const Mat3 r = b.orientation[c].toRotationMatrix();
    const Vec3 l = r * b.inertia[c].cwiseProduct(r.transpose() * b.angular_velocity[c]) +
                   local_damping(b.torque[c], b.torque[c], b.angular_velocity[c], alpha) * dt;
    const Vec3 inverse = b.inertia[c].cwiseInverse();
    Quat q = b.orientation[c];
    rotate_symmetric_top(q, r.col(0), l, inverse[0], inverse[1], 0, dt);
    q.normalize();
    EXPECT_LT(s.clumps.orientation[c].angularDistance(q), 1e-14) << c;
    const Mat3 turned = q.toRotationMatrix();
    const Vec3 w = turned * inverse.cwiseProduct(turned.transpose() * l);
    EXPECT_LT((s.clumps.angular_velocity[c] - w).norm(), 1e-13 * w.norm()) << c;
    // The subspheres follow their clump's new pose.
    for (int k = s.clumps.first_sphere[c]; k < s.clumps.first_sphere[c + 1]; ++k)
      EXPECT_LT(
          (s.spheres.position[k] - (s.clumps.position[c] + q * s.spheres.body_offset[k])).norm(),
          1e-17)
          << c;
  }
}

// A thread advances a block of clumps that starts anywhere; a clump's lane (or the loop's
// remainder) depends on where, and its bits must not.
TEST(FreeRotation, AnySplitOfTheClumpsGivesTheSameBits) {
  Specimen whole = tumbling_tops();
  const int n = static_cast<int>(whole.clumps.size());
  advance_clump_range(whole, 1e-5, 0, n);
  for (const std::vector<int>& bounds :
       {std::vector<int>{0, 1, n}, {0, 5, 19, 23, 30, n}, {0, 13, 14, 36, n}}) {
    Specimen split = tumbling_tops();
    for (std::size_t b = 0; b + 1 < bounds.size(); ++b)
      advance_clump_range(split, 1e-5, bounds[b], bounds[b + 1]);
    for (int c = 0; c < n; ++c) {
      EXPECT_EQ(split.clumps.position[c], whole.clumps.position[c]) << c;
      EXPECT_EQ(split.clumps.velocity[c], whole.clumps.velocity[c]) << c;
      EXPECT_EQ(split.clumps.orientation[c].coeffs(), whole.clumps.orientation[c].coeffs()) << c;
      EXPECT_EQ(split.clumps.angular_velocity[c], whole.clumps.angular_velocity[c]) << c;
    }
    EXPECT_EQ(split.spheres.position, whole.spheres.position);
  }
}

} // namespace
} // namespace g0lab
