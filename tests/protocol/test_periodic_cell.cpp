// The periodic cell as a boundary: its measured stress and servo stiffness against a simple
// cubic lattice's analytic values, a homogeneous flow that the damping leaves alone, periodic
// generation, the protocol's compression to p0 by the cell's servo, and the drained probe in
// the cell against the lattice's chains.
#include "../support/lattice.hpp"
#include "../support/specimens.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/integrate/leapfrog.hpp"
#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/protocol/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace g0lab {
namespace {

constexpr double lattice_radius = 1e-3, lattice_p0 = 500e3;

Specimen lattice() {
  return test::periodic_simple_cubic_lattice(4, 5, 6, lattice_radius, lattice_p0, Material{});
}

TEST(PeriodicCell, SimpleCubicLatticeStressIsItsPressureAndStiffnessItsChains) {
  Specimen s = lattice();
  const auto g =
      test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], lattice_p0, Material{});
  NeighborList list(1e-5);
  list.wrap_into_cell(s);
  list.build(s);
  ContactForces forces;
  const ForceStats stats = forces.compute(s, list, 1e-8);
  ASSERT_EQ(stats.contacts, 3 * 120); // three per sphere, each chain closed across the faces
  // Rounding only: the forces are Hertz of overlaps inverted from them (pow, sqrt) to ~1e-15.
  const Mat3 expected = lattice_p0 * Mat3::Identity();
  EXPECT_LT((s.cell->stress - expected).norm(), 1e-12 * lattice_p0) << s.cell->stress;
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(s.cell->stiffness[a] / (g.stiffness / g.spacing), 1.0, 1e-12);
  // The analysis sees the same state the same way, its volume the cell's.
  const StateMeasures m = measure_state(s, list);
  EXPECT_LT((m.love_weber - expected).norm(), 1e-12 * lattice_p0) << m.love_weber;
  for (double sigma : m.wall_stress)
    EXPECT_NEAR(sigma / lattice_p0, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.cn_sphere.raw, 6.0);
}

// A cloud too dilute to touch, every clump moving with a sheared cell whose y edge shortens at a
// constant speed: the rate of h changes at every step, and drive_cell's affine velocity changes
// keep every clump at its reduced coordinates.
TEST(PeriodicCell, ClumpsMovingWithTheCellKeepTheirReducedCoordinates) {
  Specimen s = test::generated_specimen(60, 1.5, 3, std::nullopt, true);
  s.material.local_damping = 0.7;
  PeriodicCell& cell = *s.cell;
  // Spread to a solid fraction of 0.25 / 8, so that no two clumps meet on the way.
  cell.h *= 2.0;
  for (Vec3& x : s.clumps.position)
    x = cell.origin + 2.0 * (x - cell.origin);
  s.update_sphere_positions();
  // The velocity gradient L (x moves with z at 20 1/s, y shortens at 5 1/s) times the generated
  // cubic cell's diagonal h, element by element: GCC 12.2's SLP vectorizer at -O3 with AVX-512
  // gave `L * cell.h` here a zero (1,1) element (not with -fno-tree-slp-vectorize, nor with the
  // same lines in a program of their own).
  cell.h_rate.setZero();
  cell.h_rate(0, 2) = 20.0 * cell.h(2, 2);
  cell.h_rate(1, 1) = -5.0 * cell.h(1, 1);
  const Mat3 reduced0 = cell.h.inverse();
  const double h11 = cell.h(1, 1);
  std::vector<Vec3> s0;
  for (std::size_t k = 0; k < s.clumps.size(); ++k) {
    s0.push_back(reduced0 * (s.clumps.position[k] - cell.origin));
    s.clumps.velocity[k] = cell.h_rate * s0.back();
  }
  Simulation sim(s, 1e-4, 1e-6);
  for (WallDrive& d : sim.drives)
    d = {WallMode::velocity, 0.0, 0.0};
  sim.drives[2] = sim.drives[3] = {WallMode::velocity, 0.0, 2.5 * cell.h(1, 1)}; // -5 1/s on y
  sim.cell_drive.shear(0, 2) = 20.0;
  for (int k = 0; k < 500; ++k) {
    sim.step();
    ASSERT_EQ(sim.stats().contacts, 0) << "step " << k;
  }
  const Mat3 reduced = s.cell->h.inverse();
  double worst = 0.0;
  for (std::size_t k = 0; k < s.clumps.size(); ++k) { // the stepper renumbers; ids stay
    Vec3 ds = reduced * (s.clumps.position[k] - s.cell->origin) - s0[s.clumps.id[k]];
    ds -= ds.array().round().matrix(); // a wrap moves a clump by whole edges
    worst = std::max(worst, ds.cwiseAbs().maxCoeff());
  }
  // The cell sheared by 1e-2 and shortened in y by 2.5e-3; a clump that missed one step's rate
  // change would be off by about 5e-3 * 1e-6 / 2e-3 ~ 1e-6.
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(s.cell->h(0, 2), 500 * 1e-6 * 20.0 * s.cell->h(2, 2), 1e-9 * s.cell->h(2, 2));
  EXPECT_NEAR(s.cell->h(1, 1) / h11, 1.0 - 500 * 1e-6 * 5.0, 1e-12);
}

// The local damping brakes a clump's velocity relative to the cell's flow: a clump carried fast
// along +x by the flow but slower than it is braked as moving along -x.
TEST(PeriodicCell, LocalDampingBrakesTheVelocityRelativeToTheFlow) {
  Specimen s = test::generated_specimen(60, 1.0, 3, std::nullopt, true);
  s.material.local_damping = 0.7;
  s.cell->h_rate(0, 2) = 100.0 * s.cell->h(2, 2); // x moves with z at 100 1/s
  const int k = 7;
  const Vec3 flow(100.0 * (s.clumps.position[k][2] - s.cell->origin[2]), 0.0, 0.0);
  ASSERT_GT(flow[0], 0.0);
  s.clumps.velocity[k] = flow - Vec3(0.01, 0.0, 0.0); // behind the flow
  s.clumps.force[k] = Vec3(1.0, 0.0, 0.0);            // N, all contact
  const Vec3 v0 = s.clumps.velocity[k];
  const double dt = 1e-6;
  advance_clump_range(s, dt, k, k + 1);
  // Moving along -x relative to the flow: the damping adds alpha |F| along +x.
  EXPECT_NEAR((s.clumps.velocity[k][0] - v0[0]) * s.clumps.mass[k] / dt, 1.7, 1e-9);
}

TEST(PeriodicCell, GenerationFillsTheCellWithoutOverlapAcrossItsFaces) {
  const Specimen s = test::generated_specimen(300, 2.0, 11, std::nullopt, true);
  ASSERT_TRUE(s.cell.has_value());
  EXPECT_EQ(s.clumps.size(), 300u);
  EXPECT_NEAR(s.solid_volume() / s.cell->volume(), 0.25, 1e-12);
  for (const Wall& wall : s.box.walls)
    EXPECT_FALSE(wall.active);
  Specimen wrapped = s;
  NeighborList list(0.0);
  list.wrap_into_cell(wrapped);
  list.build(wrapped);
  EXPECT_TRUE(touching_contacts(wrapped, list).empty());
  // Some subspheres do reach across the faces (the test above would pass trivially otherwise).
  int across = 0;
  for (std::size_t i = 0; i < s.spheres.size(); ++i)
    for (int a = 0; a < 3; ++a)
      across += s.spheres.position[i][a] - s.spheres.radius[i] < 0.0 ||
                s.spheres.position[i][a] + s.spheres.radius[i] > s.cell->h(a, a);
  EXPECT_GT(across, 20);
}

// The protocol's preparation in a periodic cell: the servo brings every normal stress to p0 and
// the contacts' own measure agrees; the same bits on one and two threads.
TEST(PeriodicCell, PreparationReachesTheCriteriaByTheCellServo) {
  PreparationSettings p;
  p.friction = 0.3;
  p.confining_pressure = 200e3;
  std::vector<Specimen> runs;
  const int threads_before = thread_count();
  for (int threads : {2, 1}) {
    set_openmp_thread_count(threads);
    Specimen s = test::generated_specimen(250, 1.5, 5, std::nullopt, true);
    const auto result = prepare_specimen(s, p, nullptr);
    ASSERT_EQ(result.stages.size(), 4u);
    EXPECT_LT(result.stages.back().unbalanced_ratio, p.equilibrium_ratio);
    runs.push_back(std::move(s));
  }
  set_openmp_thread_count(threads_before);
  const Specimen& s = runs[0];
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(s.boundary_stress(a), 200e3, p.stress_tolerance * 200e3);
  const auto m = measure_specimen(s, p.skin);
  // The stepper's cell stress has the dynamic term and the last step's forces; in equilibrium
  // (unbalanced ratio 1e-5) the analysis's static Love-Weber stress is the same to well within
  // the servo's tolerance.
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(m.love_weber(a, a), s.boundary_stress(a), 1e-3 * 200e3);
  EXPECT_GT(m.cn_particle.raw, 3.0);
  EXPECT_GT(m.void_ratio, 0.4);
  EXPECT_LT(m.void_ratio, 1.2);
  EXPECT_EQ(runs[0].step, runs[1].step);
  EXPECT_TRUE(runs[0].cell->h == runs[1].cell->h);
  EXPECT_TRUE(runs[0].clumps.position == runs[1].clumps.position);

  // The dynamic probes against the linear tensor of the state they start from (the held state,
  // the same for both): on this specimen the probes' G0 and G_xz were 0.18 % and 0.13 % below the
  // tensor's, nu0 0.0002 above. The tolerance of 1 %: the probes carry the geometric stiffness of
  // the forces (p0 / G ~ 0.1 %) and the few contacts that slide, which the all-sticking tensor
  // leaves out; a tensor that missed the relaxation (the affine one is 1.7 times stiffer) fails.
  ProbeSettings settings;
  settings.confining_pressure = p.confining_pressure;
  settings.time_step = 0.5 * rayleigh_time_step(s);
  settings.skin = p.skin;
  std::optional<Specimen> held;
  Specimen triaxial = s;
  const ProbeResult axial =
      run_probe(triaxial, settings, nullptr, [&](const Specimen& state) { held = state; });
  Specimen sheared = s;
  settings.shear = std::array{0, 2};
  const ProbeResult shear = run_probe(sheared, settings, nullptr);
  linear::StiffnessOptions options;
  options.skin = p.skin;
  const linear::EngineeringConstants e =
      linear::engineering_constants(linear::cell_tensor(*held, options).relaxed);
  EXPECT_NEAR(axial.levels.back().g0 / e.triaxial_g0[2], 1.0, 0.01);
  EXPECT_NEAR(axial.levels.back().nu0, e.triaxial_nu0[2], 0.01);
  EXPECT_NEAR(shear.levels.back().g0 / e.shear[1], 1.0, 0.01);
}

// The same preparation with the cell's shears stress-controlled: it ends with every shear stress
// within the stress tolerance of zero (measured: below 1 Pa after the probe; with the shear
// strains held, the test above ends at up to 9.5 kPa, 4.8 % of p0), the analysis's static stress
// agreeing, and the drained probe from it (lateral normal and shear stresses held) agrees with
// the linear solve of the same held state, which holds the same stresses (measured: G0 0.013 %
// below, nu0 3.5e-5 above).
TEST(PeriodicCell, AShearStressControlledPreparationEndsWithoutShearStress) {
  PreparationSettings p;
  p.friction = 0.3;
  p.confining_pressure = 200e3;
  Specimen s = test::generated_specimen(250, 1.5, 5, std::nullopt, true);
  s.cell->shear_stress_control = true;
  const auto result = prepare_specimen(s, p, nullptr);
  EXPECT_LT(result.stages.back().unbalanced_ratio, p.equilibrium_ratio);
  const double tolerance = p.stress_tolerance * p.confining_pressure;
  const auto m = measure_specimen(s, p.skin);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s.boundary_stress(a), p.confining_pressure, tolerance);
    const int b = (a + 1) % 3;
    EXPECT_LE(std::abs(s.cell->stress(a, b)), tolerance) << a << b;
    // As for the normal stresses above, within 1e-3 p0 of the stepper's.
    EXPECT_NEAR(m.love_weber(a, b), s.cell->stress(a, b), 1e-3 * p.confining_pressure);
  }

  ProbeSettings settings;
  settings.confining_pressure = p.confining_pressure;
  settings.time_step = 0.5 * rayleigh_time_step(s);
  settings.skin = p.skin;
  std::optional<Specimen> held;
  const ProbeResult axial =
      run_probe(s, settings, nullptr, [&](const Specimen& state) { held = state; });
  linear::StiffnessOptions options;
  options.skin = p.skin;
  options.axes = {2};
  const linear::StiffnessReport r = linear::stiffness_report(*held, options);
  EXPECT_TRUE(r.free_shears);
  // 1 %, as for the tensor above: the probe's geometric stiffness and its few sliding contacts.
  EXPECT_NEAR(axial.levels.back().g0 / r.axes[0].answer().g0, 1.0, 0.01);
  EXPECT_NEAR(axial.levels.back().nu0, r.axes[0].answer().nu0, 0.01);
}

// The drained probe in the cell: the axial strain imposed, the lateral stresses held by the
// servo; in a simple cubic lattice the chains along the axis are all that responds.
TEST(PeriodicCell, ProbeOfASimpleCubicLatticeGivesItsChainsG0AndZeroPoisson) {
  Specimen s = lattice();
  const auto g =
      test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], lattice_p0, Material{});
  ProbeSettings settings;
  settings.confining_pressure = lattice_p0;
  settings.time_step = 0.25 * rayleigh_time_step(s);
  settings.strain_rate = 2e-3; // as for the walled lattice (ProbeLattice)
  const ProbeResult r = run_probe(s, settings, nullptr);
  // 1 %: the walled lattice's tolerance, the dynamic lag of a finite probe rate.
  EXPECT_NEAR(r.levels.back().g0 / g.g0(), 1.0, 0.01);
  EXPECT_LT(std::abs(r.levels.back().nu0), 0.01);
  EXPECT_EQ(r.max_sliding_fraction, 0.0);
}

// Simple shear of the lattice in each plane: the cell's own shear probe against the lattice's
// Mindlin springs, the spheres' turning and the turning of the prestressed chains.
TEST(PeriodicCell, SimpleShearOfASimpleCubicLatticeGivesItsAnalyticShearModulus) {
  Material material;
  material.friction = 0.5; // the contacts stick: kt (gamma s / 2) << mu Fn at gamma = 1e-6
  const auto g = test::periodic_simple_cubic_geometry(
      shape::collinear_template(1.0, 1, lattice_radius).sphere_radii[0], lattice_p0, material);
  for (const std::array<int, 2> plane : {std::array{0, 2}, std::array{1, 0}, std::array{2, 1}}) {
    Specimen s = test::periodic_simple_cubic_lattice(4, 5, 6, lattice_radius, lattice_p0, material);
    ProbeSettings settings;
    settings.shear = plane;
    settings.confining_pressure = lattice_p0;
    settings.time_step = 0.25 * rayleigh_time_step(s);
    settings.strain_rate = 2e-3;
    const ProbeResult r = run_probe(s, settings, nullptr);
    // Measured within 1e-6 (the lattice is quasi-static at this rate: no sliding, no lag); 1e-4
    // is a tenth of the pressure term p0 / G = 1.1e-3, so a stress that missed the turning
    // chains would fail, as would spheres that did not turn (G_t doubled).
    EXPECT_NEAR(r.levels.back().g0 / g.simple_shear_g(), 1.0, 1e-4)
        << "plane " << plane[0] << plane[1] << ": " << r.levels.back().g0 / 1e6 << " MPa";
    EXPECT_TRUE(std::isnan(r.levels.back().nu0));
    EXPECT_EQ(r.max_sliding_fraction, 0.0);
  }
}

// A cell whose shears are stress-controlled sheds a shear stress. The lattice is sheared in xz at
// a constant rate to gamma = 1e-6, where its stress is the analytic -G gamma (compression
// positive); then the drive stops. Held at that strain, the stress stays; with the shear servo
// the cell springs back to no shear strain and no shear stress (the contacts stick, so the
// stress-free state is the unsheared one), the normal stresses at p0 all the way and the other
// two shears untouched.
TEST(PeriodicCell, ShearStressControlReleasesAShearedLattice) {
  Material material;
  material.friction = 0.5; // sticking: kt gamma s / 2 << mu Fn
  const auto g = test::periodic_simple_cubic_geometry(
      shape::collinear_template(1.0, 1, lattice_radius).sphere_radii[0], lattice_p0, material);
  const double gamma = 1e-6, rate = 2e-3; // the simple-shear lattice test's rate: quasi-static
  for (const bool control : {false, true}) {
    Specimen s = test::periodic_simple_cubic_lattice(4, 5, 6, lattice_radius, lattice_p0, material);
    s.cell->shear_stress_control = control;
    const double dt = 0.25 * rayleigh_time_step(s);
    Simulation sim(s, 1e-5, dt);
    sim.drives = servo_all(lattice_p0);
    sim.cell_drive.shear(0, 2) = rate;
    const auto shear_strain = [&] { return s.cell->h(0, 2) / s.cell->h(2, 2); };
    while (shear_strain() < gamma)
      sim.step(true);
    const double loaded = shear_strain();
    // 1e-3: the lattice's shear test holds G to 1e-4 over a fit; here one point, with the lag of
    // the last step's rate.
    EXPECT_NEAR(-s.cell->stress(0, 2) / (g.simple_shear_g() * loaded), 1.0, 1e-3) << control;
    // The rate set at the last step carries the cell one step further.
    sim.cell_drive.shear.setZero();
    sim.step(true);
    const double stopped = shear_strain();
    for (int k = 0; k < 20000; ++k) {
      sim.step(k % ContactForces::full_cell_interval == 0);
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(s.boundary_stress(a), lattice_p0, 1e-3 * lattice_p0) << k;
    }
    const double tau = -s.cell->stress(0, 2), held = g.simple_shear_g() * stopped;
    if (control) {
      // The servo's error falls by a factor (1 - gain C / C_estimate) per 10 steps: to 5e-12
      // of the strain in the 2000 updates (measured). 1e-3 fails a servo that stops short.
      EXPECT_LT(std::abs(shear_strain()), 1e-3 * stopped);
      EXPECT_LT(std::abs(tau), 1e-3 * held);
    } else {
      // The servo's normal rates (~1e-12 1/s) scale the sheared edge with the others.
      EXPECT_NEAR(shear_strain() / stopped, 1.0, 1e-9);
      EXPECT_NEAR(tau / held, 1.0, 1e-3);
    }
    EXPECT_LT(std::abs(s.cell->stress(1, 2)) + std::abs(s.cell->stress(0, 1)), 1e-6 * lattice_p0);
  }
}

// Walls cannot shear: a simple-shear probe of a walled specimen stops with the option to change.
TEST(PeriodicCell, SimpleShearOfAWalledSpecimenIsRefused) {
  Specimen s = test::simple_cubic_lattice(3, 3, 3, lattice_radius, lattice_p0, Material{});
  ProbeSettings settings;
  settings.shear = std::array{0, 2};
  settings.time_step = 1e-8;
  try {
    run_probe(s, settings, nullptr);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--shear");
  }
}

} // namespace
} // namespace g0lab
