#include "g0lab/linear/stiffness_solver.hpp"

#include "../support/lattice.hpp"
#include "../support/periodic_specimens.hpp"
#include "../support/stiffness.hpp"
#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/io/stiffness_file.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/study/measure_jobs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

namespace g0lab::linear {
namespace {

constexpr double radius = 1e-3;
constexpr double p0 = 500e3;
constexpr double skin = 1e-4;
constexpr std::array<int, 3> counts{4, 3, 5};
const char* const names[3] = {"x", "y", "z"};
// The lattice's mechanisms: in each layer normal to an axis the spheres can counter-rotate about
// that axis like gears (no slip at the in-layer contacts, pure twist at the others, frictionless
// walls), one mode per layer. Only the factor's zero pivots find them.
constexpr int lattice_gear_modes = counts[0] + counts[1] + counts[2];

double e_star(const Material& m) {
  return m.shear_modulus / (1.0 - m.poisson_ratio);
}
// Hertz inverted: the overlap that carries `force`.
double overlap_for(double force, double r_star, const Material& m) {
  return std::pow(3.0 * force / (4.0 * e_star(m) * std::sqrt(r_star)), 2.0 / 3.0);
}
double normal_stiffness(double overlap, double r_star, const Material& m) {
  return 2.0 * e_star(m) * std::sqrt(r_star * overlap);
}

Specimen lattice() {
  return test::simple_cubic_lattice(counts[0], counts[1], counts[2], radius, p0, Material{});
}
test::SimpleCubicGeometry lattice_geometry() {
  return test::simple_cubic_geometry(counts[0], counts[1], counts[2], radius, p0, Material{});
}

TEST(StiffnessSolver, SimpleCubicLatticeGivesTheAnalyticalModuli) {
  const nlohmann::json report = test::stiffness_json(lattice(), {});
  const auto g = lattice_geometry();
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(names[a]);
    const double expected =
        test::simple_cubic_g0(counts[0], counts[1], counts[2], radius, p0, Material{}, a) / 1e6;
    const auto& probe = report[names[a]];
    EXPECT_NEAR(probe["G0_tangent_MPa"].get<double>() / expected - 1.0, 0.0, 1e-6);
    EXPECT_NEAR(probe["G0_no_slip_MPa"].get<double>() / expected - 1.0, 0.0, 1e-6);
    EXPECT_LT(std::abs(probe["nu0_tangent"].get<double>()), 1e-9);
    // Every contact is normal to an axis with no shear: none reaches the Coulomb limit, so no
    // path is followed and the answer is the tangent.
    EXPECT_EQ(probe["contacts_reaching_limit"], 0);
    EXPECT_FALSE(probe.contains("path_increments"));
    EXPECT_EQ(probe["G0_MPa"], probe["G0_tangent_MPa"]);
    EXPECT_LT(std::abs(probe["nu0"].get<double>()), 1e-9);
    EXPECT_EQ(probe["sliding_contacts"], 0);
    // No Poisson coupling: the normal stiffness block is diagonal with the chain moduli.
    const auto& d = report["normal_stiffness_MPa"];
    const double daa = d[a][a].get<double>();
    EXPECT_NEAR(daa / (g.chain_modulus(a) / 1e6) - 1.0, 0.0, 1e-6);
    for (int b = 0; b < 3; ++b) {
      if (b != a) {
        EXPECT_LT(std::abs(d[b][a].get<double>()), 1e-9 * daa);
      }
    }
  }
  EXPECT_EQ(report["G0_MPa"], report["z"]["G0_MPa"]);
  EXPECT_EQ(report["rattlers_removed"], 0);
  EXPECT_EQ(report["floppy_modes"], lattice_gear_modes);
  EXPECT_EQ(report["dofs"], 6 * counts[0] * counts[1] * counts[2] + 6);
}

TEST(StiffnessSolver, RattlersArePeeledIterativelyAndLeaveG0Unchanged) {
  Specimen s = lattice();
  const auto g = lattice_geometry();
  const double small = 0.3 * s.templates[0].sphere_radii[0];
  s.templates.push_back(shape::collinear_template(1.0, 1, small));
  const Vec3 corner = s.clumps.position[0];
  const Vec3 diagonal = Vec3::Ones().normalized();
  const double gap = 1e-3 * small; // overlap of each contact of the loose spheres
  // Loose sphere 1 touches lattice sphere 0 and loose sphere 2, which touches nothing else: 2 goes
  // first, then 1. Loose sphere 3 floats in the next cell's void.
  const Vec3 first = corner + (g.radius + small - gap) * diagonal;
  s.add_clump(1, first, Quat::Identity());
  s.add_clump(1, first + (2.0 * small - gap) * diagonal, Quat::Identity());
  s.add_clump(1, corner + 1.5 * Vec3(g.spacing[0], g.spacing[1], g.spacing[2]), Quat::Identity());

  const nlohmann::json report = test::stiffness_json(s, {});
  EXPECT_EQ(report["rattlers_removed"], 3);
  EXPECT_EQ(report["floppy_modes"], lattice_gear_modes);
  EXPECT_EQ(report["dofs"], 6 * counts[0] * counts[1] * counts[2] + 6);
  const double expected =
      test::simple_cubic_g0(counts[0], counts[1], counts[2], radius, p0, Material{}) / 1e6;
  EXPECT_NEAR(report["z"]["G0_tangent_MPa"].get<double>() / expected - 1.0, 0.0, 1e-6);
}

// Two spheres whose contact normal is at 45 degrees in the x-z plane; A leans on the x- and z-
// walls, B on the x+ and z+ walls. Rotations are locked, so the state is in equilibrium with the
// contact force on B at gamma = 45 - atan(mu) degrees from x: exactly on the Coulomb cone, on its
// x side. The column x of the normal stiffness (x walls in by h, the others fixed) then has the
// closed form of a 2x2 problem for A's displacement (B moves opposite by symmetry).
struct InclinedPair {
  Specimen specimen;
  double kn, kt, kwx, kwz;
  Vec3 normal, slip; // slip: direction of the shear on A
};

InclinedPair inclined_pair() {
  InclinedPair p;
  Specimen& s = p.specimen;
  s.rotation_locked = true;
  s.templates.push_back(shape::collinear_template(1.0, 1, radius));
  const Material& m = s.material;
  const double r = s.templates[0].sphere_radii[0];
  const double alpha = pi / 4, beta = std::atan(m.friction), gamma = alpha - beta;
  const double overlap = 2e-6;
  p.normal = Vec3(std::cos(alpha), 0.0, std::sin(alpha));
  const double fn = 4.0 / 3.0 * e_star(m) * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
  const double force = fn / std::cos(beta); // |contact force on B|
  const Vec3 on_b = force * Vec3(std::cos(gamma), 0.0, std::sin(gamma));
  const Vec3 shear_on_a = -(on_b - fn * p.normal);
  p.slip = shear_on_a.normalized();
  const double wx = overlap_for(on_b.x(), r, m), wz = overlap_for(on_b.z(), r, m);
  const Vec3 a = Vec3::Zero(), b = a + (2.0 * r - overlap) * p.normal;
  s.box = WallBox::cube(Vec3(a.x() - r + wx, -5 * r, a.z() - r + wz),
                        Vec3(b.x() + r - wx, 5 * r, b.z() + r - wz));
  s.add_clump(0, a, Quat::Identity());
  s.add_clump(0, b, Quat::Identity());
  s.pair_history.pair.push_back({0, 1});
  s.pair_history.shear.push_back(shear_on_a);
  const double contact_radius = std::sqrt(0.5 * r * overlap);
  p.kn = 2.0 * e_star(m) * contact_radius;
  p.kt = 8.0 * m.effective_shear() * contact_radius;
  p.kwx = normal_stiffness(wx, r, m);
  p.kwz = normal_stiffness(wz, r, m);
  return p;
}

struct PairAnswer {
  double dxx, dzx;  // d_sigma_x / d_eps_x, d_sigma_z / d_eps_x
  double slip_rate; // trial shear rate along the slip direction minus mu dFn: > 0 loads it
};

// A's displacement (xi, zeta) solves (2 K + diag(kwx, kwz)) (xi, zeta) = (kwx h, 0), K the
// contact tangent in the x-z plane; B moves by -(xi, zeta).
PairAnswer pair_answer(const InclinedPair& p, bool sliding, double h) {
  const Specimen& s = p.specimen;
  const double mu = s.material.friction;
  const Eigen::Vector2d n(p.normal.x(), p.normal.z()), t(p.slip.x(), p.slip.z());
  const Eigen::Matrix2d k =
      sliding ? Eigen::Matrix2d(p.kn * n * n.transpose() - mu * p.kn * t * n.transpose())
              : Eigen::Matrix2d(p.kn * n * n.transpose() + p.kt * t * t.transpose());
  const Eigen::Vector2d u = (2.0 * k + Eigen::Vector2d(p.kwx, p.kwz).asDiagonal().toDenseMatrix())
                                .lu()
                                .solve(Eigen::Vector2d(p.kwx * h, 0.0));
  const Eigen::Vector2d d = 2.0 * u; // A relative to B
  const double eps = 2.0 * h / s.box.length(0);
  return {p.kwx * (h - u.x()) / s.box.area(0) / eps, -p.kwz * u.y() / s.box.area(2) / eps,
          -p.kt * t.dot(d) - mu * p.kn * n.dot(d)};
}

TEST(StiffnessSolver, ContactAtTheCoulombLimitSlidesWhenLoadedAndSticksWhenUnloaded) {
  const InclinedPair p = inclined_pair();
  StiffnessOptions options;
  options.axes = {};
  for (const double strain : {1e-6, -1e-6}) {
    SCOPED_TRACE(strain);
    options.strain = strain;
    const double h = 0.5 * strain * p.specimen.box.length(0);
    // Compression turns the force on B further towards x, out of the cone: the sticking answer
    // would exceed mu Fn, and the sliding one slips forward. Extension turns it inside the cone.
    const PairAnswer stick = pair_answer(p, false, h), slide = pair_answer(p, true, h);
    const bool loaded = strain > 0;
    EXPECT_EQ(stick.slip_rate > 0, loaded);
    const PairAnswer& expected = loaded ? slide : stick;
    if (loaded) {
      EXPECT_GT(slide.slip_rate, 0.0);
    }

    const nlohmann::json report = test::stiffness_json(p.specimen, options);
    EXPECT_EQ(report["contacts_at_limit"], 1);
    EXPECT_EQ(report["normal_stiffness_sliding_contacts"][0], loaded ? 1 : 0);
    const auto& d = report["normal_stiffness_MPa"];
    EXPECT_NEAR(d[0][0].get<double>() / (expected.dxx / 1e6) - 1.0, 0.0, 1e-9);
    EXPECT_NEAR(d[2][0].get<double>() / (expected.dzx / 1e6) - 1.0, 0.0, 1e-9);
    const auto& d0 = report["normal_stiffness_no_slip_MPa"];
    EXPECT_NEAR(d0[0][0].get<double>() / (stick.dxx / 1e6) - 1.0, 0.0, 1e-9);
    // The common y translation of the pair is the one floppy mode (rotations are locked).
    EXPECT_EQ(report["floppy_modes"], 1);
  }
  EXPECT_GT(pair_answer(p, false, 1.0).dxx / pair_answer(p, true, 1.0).dxx, 1.05);
}

// Expected prestressed probe of the lattice: the displacements stay separable and rotation-free,
// so the geometric stiffness does no work; what changes is the boundary at constant stress
// p0: each lateral wall's force follows its area, dF_b = -p0 A_b (sum of the other two strains),
// and d_sigma_a = E_a eps_a + p0 (eps_b + eps_c). With E_b the chain moduli this is a 2x2 problem
// for the lateral strains; to first order G0 drops by p0 / E and nu0 = p0 / E.
struct Expected {
  double g0, nu0;
};
Expected lattice_prestress(const test::SimpleCubicGeometry& g, int a) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const double eb = g.chain_modulus(b), ec = g.chain_modulus(c), ea = g.chain_modulus(a);
  Eigen::Matrix2d m;
  m << 1.0, p0 / eb, p0 / ec, 1.0;
  const Eigen::Vector2d lateral = m.lu().solve(Eigen::Vector2d(-p0 / eb, -p0 / ec));
  const double stress = ea + p0 * lateral.sum();
  return {0.5 * stress / (1.0 - 0.5 * lateral.sum()), -0.5 * lateral.sum()};
}

TEST(StiffnessSolver, PrestressChangesTheLatticeG0ByTheBoundaryTermsOnly) {
  StiffnessOptions options;
  options.prestress = true;
  const nlohmann::json report = test::stiffness_json(lattice(), options);
  const auto g = lattice_geometry();
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(names[a]);
    const auto& probe = report[names[a]];
    const Expected e = lattice_prestress(g, a);
    const double plain = 0.5 * g.chain_modulus(a);
    EXPECT_NEAR(probe["G0_prestress_MPa"].get<double>() / (e.g0 / 1e6) - 1.0, 0.0, 1e-9);
    EXPECT_NEAR(probe["nu0_prestress"].get<double>(), e.nu0, 1e-9);
    EXPECT_NEAR(probe["prestress_change"].get<double>(), e.g0 / plain - 1.0, 1e-9);
    EXPECT_LT(probe["prestress_change"].get<double>(), -1e-4); // about -p0 / E
    EXPECT_NEAR(probe["G0_tangent_MPa"].get<double>() / (plain / 1e6) - 1.0, 0.0, 1e-6);
  }
  EXPECT_EQ(report["prestress_change"], report["z"]["prestress_change"]);
}

// Places clump `c` along `direction` from `origin` so that its deepest overlap with the clumps
// before it is `overlap`.
void place_touching(Specimen& s, int c, const Vec3& origin, const Vec3& direction, double overlap) {
  const auto deepest = [&](double t) {
    s.clumps.position[c] = origin + t * direction;
    s.update_sphere_positions();
    double most = -1e300;
    for (int i = s.clumps.first_sphere[c]; i < s.clumps.first_sphere[c + 1]; ++i)
      for (int j = 0; j < s.clumps.first_sphere[c]; ++j)
        most = std::max(most, s.spheres.radius[i] + s.spheres.radius[j] -
                                  (s.spheres.position[i] - s.spheres.position[j]).norm());
    return most;
  };
  double near = 0.0, far = 1e-2;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (near + far);
    (deepest(mid) > overlap ? near : far) = mid;
  }
  deepest(far);
}

// Three AR 1.5 clumps at odd orientations, touching each other and two walls, with shear below
// the Coulomb limit on every pair contact: a generic state, not in equilibrium.
// A shear of 0.4 mu Fn in a random direction of the tangent plane of the contact geometry g.
Vec3 random_shear(const Material& m, const contact::ContactGeometry& g, std::mt19937& rng,
                  std::normal_distribution<double>& gauss) {
  const double fn = contact::hertz_normal(m.effective_young(), g.radius, g.overlap).force;
  Vec3 t(gauss(rng), gauss(rng), gauss(rng));
  t = (t - t.dot(g.normal) * g.normal).normalized();
  return 0.4 * m.friction * fn * t;
}

Specimen frictional_cluster() {
  Specimen s;
  s.templates.push_back(shape::protocol_template(1.5, 1e-3));
  const Quat q1(Eigen::AngleAxisd(0.9, Vec3(0.3, -0.5, 1.0).normalized()));
  const Quat q2(Eigen::AngleAxisd(2.1, Vec3(-0.7, 0.2, 0.4).normalized()));
  s.add_clump(0, Vec3::Zero(), Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY())));
  s.add_clump(0, Vec3::Zero(), q1);
  place_touching(s, 1, Vec3::Zero(), Vec3(0.2, 1.0, 0.1).normalized(), 2e-5);
  s.add_clump(0, Vec3::Zero(), q2);
  place_touching(s, 2, Vec3(0.0, 0.6e-3, 0.0), Vec3(0.1, 0.2, 1.0).normalized(), 1.5e-5);
  Vec3 lower = Vec3::Constant(1e300), upper = Vec3::Constant(-1e300);
  for (std::size_t i = 0; i < s.spheres.size(); ++i) {
    lower = lower.cwiseMin(s.spheres.position[i] - Vec3::Constant(s.spheres.radius[i]));
    upper = upper.cwiseMax(s.spheres.position[i] + Vec3::Constant(s.spheres.radius[i]));
  }
  s.box = WallBox::cube(lower + Vec3(2e-6, -1e-3, 1.5e-6), upper + Vec3(1e-3, 1e-3, 1e-3));

  NeighborList list(skin);
  list.build(s);
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const auto g = contact::sphere_pair_geometry(s.spheres, i, list.partner[e]);
      if (!g.touching())
        continue;
      s.pair_history.pair.push_back({i, list.partner[e]});
      s.pair_history.shear.push_back(random_shear(s.material, g, rng, gauss));
    }
  return s;
}

// The followed path's Newton step needs the derivative of a contact's law over a step that
// carries it past the Coulomb cap: the sliding fraction and the slip direction move with the
// displacement. Checked against central differences of the law itself, and the law against its
// defining property: at the end of the step the shear along the slip direction is on the cap
// mu (Fn + kn dn).
TEST(StiffnessSolver, CrossingStepLawAndItsDerivative) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const double kn = 2.0e6, kt = 1.7e6, fn = 0.8, mu = 0.5;
  // Shear at 80 % of the cap, tilted; the step moves the contact point across and slightly in.
  const Eigen::Vector3d across = n.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d other = n.cross(across);
  const Eigen::Vector3d shear = 0.8 * mu * fn * (0.8 * across + 0.6 * other);
  const Eigen::Vector3d d = -2.0e-7 * across + 0.7e-7 * other + 0.4e-7 * n;
  const StepLaw law = crossing_step_law(n, kn, kt, fn, shear, mu, d);
  ASSERT_TRUE(law.crosses);
  EXPECT_GT(law.sliding_fraction, 0.05);
  EXPECT_LT(law.sliding_fraction, 0.95);
  const Eigen::Vector3d end = shear + law.force - law.force.dot(n) * n;
  EXPECT_NEAR(law.direction.dot(end), mu * (fn + kn * n.dot(d)), 1e-12 * mu * fn);
  EXPECT_NEAR(law.force.dot(n), -kn * n.dot(d), 1e-12 * kn * d.norm());

  Eigen::Matrix3d numeric;
  const double h = 1e-5 * d.norm();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
    numeric.col(i) = (crossing_step_law(n, kn, kt, fn, shear, mu, d + e).force -
                      crossing_step_law(n, kn, kt, fn, shear, mu, d - e).force) /
                     (2 * h);
  }
  // Central differences are exact for the linear parts and O(h^2) for the rest; the law with its
  // fraction and direction frozen misses them by 5-60 % of its norm on the specimens of the tests.
  EXPECT_LT((numeric - law.derivative).norm(), 1e-6 * law.derivative.norm());
}

// Moves clump c by u and turns it by theta over one step dt, as the time stepper would.
void move_clump(Specimen& p, int c, const Vec3& u, const Vec3& theta, double dt) {
  p.clumps.position[c] += u;
  p.clumps.velocity[c] = u / dt;
  if (theta.norm() > 0)
    p.clumps.orientation[c] =
        (Quat(Eigen::AngleAxisd(theta.norm(), theta.normalized())) * p.clumps.orientation[c])
            .normalized();
  p.clumps.angular_velocity[c] = theta / dt;
}

// Central differences of the stepper's generalised forces g(dq) (dq on the unscaled DOFs of
// contact_tangent) against the tangent, -dg/dq = K, on the DOFs scaled by `scale` (to N/m), to
// 1e-7 of the largest entry; without the geometric stiffness the tangent does not match.
void expect_tangent_matches_differences(
    const Specimen& s, const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& generalised,
    const Eigen::VectorXd& scale) {
  const Eigen::Index dofs = scale.size();
  Eigen::MatrixXd fd(dofs, dofs);
  for (Eigen::Index j = 0; j < dofs; ++j) {
    const double h = 1e-10 * scale[j];
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(dofs);
    dq[j] = h;
    fd.col(j) = -(generalised(dq) - generalised(-dq)) / (2.0 * h);
  }
  const auto scaled = [&](const Eigen::MatrixXd& k) {
    return Eigen::MatrixXd(scale.asDiagonal() * k * scale.asDiagonal());
  };
  const Eigen::MatrixXd k = scaled(Eigen::MatrixXd(contact_tangent(s, skin, true)));
  const Eigen::MatrixXd material = scaled(Eigen::MatrixXd(contact_tangent(s, skin, false)));
  const Eigen::MatrixXd reference = scaled(fd);
  const double size = reference.cwiseAbs().maxCoeff();
  EXPECT_LT((reference - k).cwiseAbs().maxCoeff(), 1e-7 * size);
  // The geometric part is what makes the difference: without it the kernel is not matched.
  EXPECT_GT((reference - material).cwiseAbs().maxCoeff(), 1e-4 * size);
}

TEST(StiffnessSolver, TangentMatchesFiniteDifferencesOfTheForceKernel) {
  const Specimen s = frictional_cluster();
  const int n = static_cast<int>(s.clumps.size());
  const int dofs = 6 * n + 6;
  NeighborList list(skin);
  list.seed_history(s.pair_history, s.wall_history);
  list.build(s);
  const auto shear = list.shear;
  int pairs = 0;
  for (const auto& f : shear)
    pairs += f.squaredNorm() > 0;
  ASSERT_GE(pairs, 3);
  ContactForces forces;
  const double dt = 1e-7;

  // Generalised contact forces after moving by dq over one step, as the time stepper sees them.
  const auto generalised = [&](const Eigen::VectorXd& dq) {
    Specimen p = s;
    for (int c = 0; c < n; ++c)
      move_clump(p, c, dq.segment<3>(6 * c), dq.segment<3>(6 * c + 3), dt);
    for (int w = 0; w < 6; ++w) {
      p.box.walls[w].position += dq[6 * n + w];
      p.box.walls[w].velocity = dq[6 * n + w] / dt;
    }
    p.update_sphere_positions();
    list.shear = shear;
    forces.compute(p, list, dt);
    Eigen::VectorXd g(dofs);
    for (int c = 0; c < n; ++c) {
      g.segment<3>(6 * c) = p.clumps.force[c];
      g.segment<3>(6 * c + 3) = p.clumps.torque[c];
    }
    for (int w = 0; w < 6; ++w)
      g[6 * n + w] = -p.box.walls[w].inward_sign() * p.box.walls[w].force;
    return g;
  };

  // Compare on DOFs scaled to N/m (rotations times the subsphere radius).
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(dofs);
  for (int c = 0; c < n; ++c)
    scale.segment<3>(6 * c + 3).setConstant(1.0 / s.spheres.radius[0]);
  expect_tangent_matches_differences(s, generalised, scale);
}

// Two spheres in a row along x between the x walls, nothing else: each can pivot about its
// contact with the other (3 modes each, found in its own block) and the pair can translate
// along y and z (2 modes, found as zero pivots). The x column is three springs in series.
Specimen sphere_row(double force) {
  Specimen s;
  s.templates.push_back(shape::collinear_template(1.0, 1, radius));
  const double r = s.templates[0].sphere_radii[0];
  const double dw = overlap_for(force, r, s.material), dp = overlap_for(force, 0.5 * r, s.material);
  const Vec3 a(r - dw, 0.0, 0.0), b = a + Vec3(2.0 * r - dp, 0.0, 0.0);
  s.box = WallBox::cube(Vec3(0.0, -3 * r, -3 * r), Vec3(b.x() + r - dw, 3 * r, 3 * r));
  s.add_clump(0, a, Quat::Identity());
  s.add_clump(0, b, Quat::Identity());
  return s;
}

// The same in a periodic cell, with its six strains as DOFs: 40 AR 1.5 clumps squeezed into a
// cell they overlap across (triclinic, so that the images' shifts have every component), every
// touching pair given a shear of 0.4 mu Fn. A strain E moves the clumps and the cell affinely,
// x -> x + E (x - origin) and h -> h + E h, over one step; its generalised force is the volume
// times the contacts' compressive stress (the stepper's measurement; its dynamic term is
// quadratic in the motion and drops out of central differences).
TEST(StiffnessSolver, PeriodicTangentMatchesFiniteDifferencesOfTheForceKernel) {
  Specimen s = test::periodic_specimen(40, 1.5, 4, 0.8, 0.1);
  const int n = static_cast<int>(s.clumps.size());
  const int dofs = 6 * n + 6;
  NeighborList list(skin);
  list.wrap_into_cell(s);
  list.build(s);
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  int inside = 0, across = 0;
  for (int i = 0; i + 1 < static_cast<int>(list.row_start.size()); ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const auto g = contact::sphere_pair_geometry(s.spheres, i, list.partner[e],
                                                   s.cell->shift(list.image[e]));
      if (!g.touching())
        continue;
      list.shear[e] = random_shear(s.material, g, rng, gauss);
      ++(list.image[e] == PeriodicCell::no_image ? inside : across);
    }
  ASSERT_GE(inside, 3);
  ASSERT_GE(across, 3);
  list.export_history(s.pair_history, s.wall_history);
  const auto shear = list.shear;
  ContactForces forces;
  const double dt = 1e-7;
  const auto voigt = [](const Eigen::Matrix<double, 6, 1>& e) {
    Mat3 m;
    m << e[0], 0.5 * e[5], 0.5 * e[4], 0.5 * e[5], e[1], 0.5 * e[3], 0.5 * e[4], 0.5 * e[3], e[2];
    return m;
  };
  const auto generalised = [&](const Eigen::VectorXd& dq) {
    Specimen p = s;
    const Mat3 strain = voigt(Eigen::Matrix<double, 6, 1>(dq.tail<6>()));
    PeriodicCell& cell = *p.cell;
    for (int c = 0; c < n; ++c)
      move_clump(p, c, dq.segment<3>(6 * c) + strain * (p.clumps.position[c] - cell.origin),
                 dq.segment<3>(6 * c + 3), dt);
    cell.h_rate = strain * cell.h / dt;
    cell.h += strain * cell.h;
    p.update_sphere_positions();
    list.shear = shear;
    forces.compute(p, list, dt, true);
    Eigen::VectorXd g(dofs);
    for (int c = 0; c < n; ++c) {
      g.segment<3>(6 * c) = p.clumps.force[c];
      g.segment<3>(6 * c + 3) = p.clumps.torque[c];
    }
    const Mat3 moment = cell.volume() * cell.stress;
    g.tail<6>() << moment(0, 0), moment(1, 1), moment(2, 2), moment(1, 2), moment(0, 2),
        moment(0, 1);
    return g;
  };
  // DOFs scaled to N/m: rotations times the subsphere radius, strains times the cell's size.
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(dofs);
  for (int c = 0; c < n; ++c)
    scale.segment<3>(6 * c + 3).setConstant(1.0 / s.spheres.radius[0]);
  scale.tail<6>().setConstant(1.0 / std::cbrt(s.cell->volume()));
  expect_tangent_matches_differences(s, generalised, scale);
}

TEST(StiffnessSolver, FloppyModesAreFixedExplicitlyAndCounted) {
  const double force = 1.0;
  const Specimen s = sphere_row(force);
  StiffnessOptions options;
  options.axes = {};
  const nlohmann::json report = test::stiffness_json(s, options);
  EXPECT_EQ(report["floppy_modes"], 8);
  EXPECT_EQ(report["rattlers_removed"], 0);
  const double r = s.templates[0].sphere_radii[0];
  const double kw = normal_stiffness(overlap_for(force, r, s.material), r, s.material);
  const double kp = normal_stiffness(overlap_for(force, 0.5 * r, s.material), 0.5 * r, s.material);
  const double series = 1.0 / (2.0 / kw + 1.0 / kp);
  const double expected = series * s.box.length(0) / s.box.area(0) / 1e6;
  EXPECT_NEAR(report["normal_stiffness_MPa"][0][0].get<double>() / expected - 1.0, 0.0, 1e-9);
  EXPECT_LT(std::abs(report["normal_stiffness_MPa"][1][0].get<double>()), 1e-9 * expected);
}

TEST(StiffnessSolver, FreeWallWithoutContactsIsReported) {
  StiffnessOptions options;
  options.axes = {2};
  try {
    stiffness_report(sphere_row(1.0), options);
    ADD_FAILURE() << "no RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("y+ wall touches no load-bearing clump"),
              std::string::npos)
        << e.what();
  }
}

TEST(StiffnessSolver, RejectsBadOptions) {
  const Specimen s = sphere_row(1.0);
  const auto key_of = [&](const StiffnessOptions& o) {
    try {
      stiffness_report(s, o);
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("none");
  };
  StiffnessOptions o;
  o.axes = {2, 2};
  EXPECT_EQ(key_of(o), "--axes");
  o.axes = {3};
  EXPECT_EQ(key_of(o), "--axes");
  o = {};
  o.strain = 0.0;
  EXPECT_EQ(key_of(o), "stiffness.strain");
  o = {};
  o.skin = -1.0;
  EXPECT_EQ(key_of(o), "stiffness.skin");
  o = {};
  o.path_steps = 1; // a followed path needs at least three points to fit
  EXPECT_EQ(key_of(o), "stiffness.path_steps");
}

TEST(StiffnessSolver, CommandWritesStiffnessJsonBesideTheSpecimen) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("g0lab_stiffness_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  io::save_specimen(lattice(), dir / "specimen");
  StiffnessOptions options;
  options.axes = {2};
  const StiffnessReport report = study::stiffness_of_directory(dir, options);
  nlohmann::json j = io::read_json(dir / "stiffness.json");
  EXPECT_EQ(j["state"], "specimen");
  j.erase("state");
  EXPECT_EQ(j, io::to_json(report));
  EXPECT_TRUE(stiffness_warnings(report).empty());
  // What a study reads back.
  const io::StoredStiffness stored = io::read_stiffness_file(dir / "stiffness.json");
  EXPECT_EQ(stored.state, "specimen");
  EXPECT_TRUE(stored.current_path_model);
  EXPECT_EQ(stored.axes, options.axes);
  EXPECT_EQ(stored.g0_mpa, report.axes[0].answer().g0 / 1e6);
  EXPECT_EQ(stored.elastic_mpa->g0, report.axes[0].elastic.g0 / 1e6);
  EXPECT_FALSE(stored.prestress_mpa);
  const double expected =
      test::simple_cubic_g0(counts[0], counts[1], counts[2], radius, p0, Material{}) / 1e6;
  EXPECT_NEAR(j["z"]["G0_tangent_MPa"].get<double>() / expected - 1.0, 0.0, 1e-6);
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace g0lab::linear
