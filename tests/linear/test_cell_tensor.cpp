// The stiffness tensor of a periodic specimen by linear response: a simple cubic lattice against
// its analytic moduli, and a disordered packing against the dynamic probes of the same state.
#include "g0lab/linear/stiffness_solver.hpp"

#include "../support/lattice.hpp"
#include "../support/specimens.hpp"
#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/integrate/leapfrog.hpp"

#include <gtest/gtest.h>

namespace g0lab::linear {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;

// Every chain along an axis is a series of Hertz springs (C_aa = kn / s, no Poisson coupling);
// a shear of two axes shears both contact sets by gamma s / 2, so C_44.. = kt / (2 s) (without
// the geometric term: the dynamic probe's G_ab is this minus p0, PeriodicCell.SimpleShear...).
// The spheres are centres of symmetry, so relaxing them changes nothing: relaxed = affine.
TEST(CellTensor, SimpleCubicLatticeGivesItsAnalyticModuliRelaxedAndAffine) {
  Material material;
  material.friction = 0.5; // kt > 0
  const double radius = 1e-3, p0 = 500e3;
  Specimen s = test::periodic_simple_cubic_lattice(4, 5, 6, radius, p0, material);
  const auto g = test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  Mat6 expected = Mat6::Zero();
  for (int a = 0; a < 3; ++a) {
    expected(a, a) = g.stiffness / g.spacing;
    expected(a + 3, a + 3) = 0.5 * g.shear_stiffness / g.spacing;
  }
  StiffnessOptions options;
  options.skin = 1e-5;
  const CellTensor t = cell_tensor(s, options);
  EXPECT_EQ(t.contacts, 360u);
  // Rounding: the lattice's overlaps come from inverting Hertz (pow) to ~1e-15.
  EXPECT_LT((t.affine - expected).norm(), 1e-10 * expected.norm()) << t.affine;
  EXPECT_LT((t.relaxed - expected).norm(), 1e-10 * expected.norm()) << t.relaxed;
  const EngineeringConstants e = engineering_constants(t.relaxed);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(e.triaxial_g0[a] / g.g0(), 1.0, 1e-10); // the triaxial probe's kn / (2 s)
    EXPECT_NEAR(e.triaxial_nu0[a], 0.0, 1e-12);
  }
}

// The cell's drained triaxial probe with the geometric stiffness, on the same lattice: the axial
// strain e (compression) shortens the chains across the axis' cross-section spacing, so to hold
// the lateral Cauchy stress F_b / (s_a s_c) at p0 the lateral chains must unload: lateral strain
// e_l = p0 e / (E + p0) in extension, E = kn / s, and the axial stress rises by E e - 2 p0 e_l.
// So G0 = (E e - 2 p0 e_l) / (2 (e + e_l)) = (E - p0) / 2 and nu0 = p0 / (E + p0), to first
// order; without the geometric stiffness G0 = E / 2 and nu0 = 0.
TEST(CellTensor, TheCellProbeOfTheLatticeHasItsGeometricStiffness) {
  Material material;
  material.friction = 0.5;
  const double radius = 1e-3, p0 = 500e3;
  const Specimen s = test::periodic_simple_cubic_lattice(4, 5, 6, radius, p0, material);
  const auto g = test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  StiffnessOptions options;
  options.skin = 1e-5;
  options.prestress = true;
  const StiffnessReport r = stiffness_report(s, options);
  const double e = g.stiffness / g.spacing;
  ASSERT_EQ(r.axes.size(), 3u);
  for (const AxisStiffness& a : r.axes) {
    SCOPED_TRACE(a.axis);
    EXPECT_NEAR(a.tangent.g0 / (0.5 * e), 1.0, 1e-9);
    EXPECT_NEAR(a.tangent.nu0, 0.0, 1e-12);
    ASSERT_TRUE(a.prestress);
    // First order in p0 / E = 1.1e-3: the second-order terms are ~1e-6 of G0.
    EXPECT_NEAR(a.prestress->g0 / (0.5 * (e - p0)), 1.0, 1e-5);
    EXPECT_NEAR(a.prestress->nu0 / (p0 / (e + p0)), 1.0, 1e-2);
  }
}

// The Coulomb limit in the tensor: the same lattice, rotation-locked, with every contact of the
// chains along x holding the full shear mu Fn along z (on the sphere at the contact's -x side
// along -z: each sphere's two such contacts cancel). The column of g_xz at the solve's strain
// -1e-6 loads those contacts further along their shear, so they slide and the shear follows
// mu dFn = 0: only the chains along z keep their Mindlin springs, C_55 = kt / (4 s). Every other
// column leaves them sticking (compression raises their cap; the shears g_yz, g_xy move them
// across their shear, which is neutral at vanishing strain), and the spheres, all equivalent,
// stay affine.
TEST(CellTensor, ChainsAtTheCoulombLimitSlideInTheColumnThatLoadsThem) {
  Material material;
  material.friction = 0.5;
  const double radius = 1e-3, p0 = 500e3;
  const int nx = 4, ny = 5, nz = 6;
  Specimen s = test::periodic_simple_cubic_lattice(nx, ny, nz, radius, p0, material);
  s.rotation_locked = true;
  const auto g = test::periodic_simple_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  const auto index = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int minus = index(i, j, k), plus = index((i + 1) % nx, j, k);
        const Vec3 on_minus = -material.friction * g.force * Vec3::UnitZ();
        s.pair_history.pair.push_back({std::min(minus, plus), std::max(minus, plus)});
        s.pair_history.shear.push_back(minus < plus ? on_minus : Vec3(-on_minus));
      }
  StiffnessOptions options;
  options.skin = 1e-5;
  const CellTensor t = cell_tensor(s, options);
  ASSERT_EQ(t.contacts, 360u);
  EXPECT_EQ(t.contacts_at_limit, 120u);
  EXPECT_TRUE(t.slip_converged);
  Mat6 expected = Mat6::Zero();
  for (int a = 0; a < 3; ++a) {
    expected(a, a) = g.stiffness / g.spacing;
    expected(a + 3, a + 3) = 0.5 * g.shear_stiffness / g.spacing;
  }
  EXPECT_LT((t.relaxed - expected).norm(), 1e-10 * expected.norm()) << t.relaxed;
  for (int j = 0; j < 6; ++j)
    EXPECT_EQ(t.sliding_contacts[j], j == 4 ? 120u : 0u) << j;
  expected(4, 4) = 0.25 * g.shear_stiffness / g.spacing;
  EXPECT_LT((t.coulomb - expected).norm(), 1e-10 * expected.norm()) << t.coulomb;
  // The tangent is exact here (the sliding contacts' shear stays at the cap): no path.
  EXPECT_EQ(t.followed, (std::array<bool, 6>{}));
}

// A face-centred cubic lattice of equal spheres in a periodic cell at isotropic pressure p0: n^3
// conventional cells of side a = sqrt(2) d, every sphere touching its 12 neighbours at the centre
// distance d = 2 r - delta. Its Love-Weber stress per sphere (volume d^3 / sqrt(2)) is
// p0 = 2 sqrt(2) F / d^2, which with Hertz, F = (4/3) E* sqrt(r / 2) delta^1.5, fixes F, delta
// and d (found together by fixed-point iteration), kn = 2 E* sqrt(r delta / 2) and the Mindlin
// kt = 8 G* sqrt(r delta / 2). Every sphere is a centre of symmetry, so a homogeneous strain
// moves none of them relative to the affine field and turns none: relaxed = affine. The energy
// per volume, (sqrt(2) / (4 d)) sum over the 12 neighbours of kn (n.e.n)^2 + kt (|e n|^2 -
// (n.e.n)^2), gives C_11 = sqrt(2) (kn + kt) / d, C_12 = (kn - kt) / (sqrt(2) d), C_44 = (kn + kt)
// / (sqrt(2) d), cubic (Zener ratio 2 (kn + kt) / (kn + 3 kt), 2 for central forces, where the
// Cauchy relation C_12 = C_44 holds). Without the geometric stiffness, as the tensor has none.
struct FaceCentredCubic {
  double spacing = 0.0, kn = 0.0, kt = 0.0;
  Mat6 tensor() const {
    const double c11 = std::sqrt(2.0) * (kn + kt) / spacing;
    const double c12 = (kn - kt) / (std::sqrt(2.0) * spacing);
    const double c44 = (kn + kt) / (std::sqrt(2.0) * spacing);
    Mat6 c = Mat6::Zero();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        c(i, j) = i == j ? c11 : c12;
      c(i + 3, i + 3) = c44;
    }
    return c;
  }
};

FaceCentredCubic face_centred_cubic_geometry(double radius, double p0, const Material& m) {
  const test::LatticeContacts c =
      test::lattice_contacts(radius, p0, 1.0 / (2.0 * std::sqrt(2.0)), m);
  return {c.spacing, c.stiffness, c.shear_stiffness};
}

// `rotation` turns the lattice and its cell (whose edges then have every component).
Specimen face_centred_cubic_lattice(int n, double radius, double p0, const Material& material,
                                    const Mat3& rotation = Mat3::Identity()) {
  Specimen s = test::periodic_sphere_specimen(radius, material);
  const FaceCentredCubic g =
      face_centred_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  const double a = std::sqrt(2.0) * g.spacing;
  PeriodicCell cell;
  cell.h = (n * a) * rotation;
  s.cell = cell;
  const std::array<Vec3, 4> basis{Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5),
                                  Vec3(0, 0.5, 0.5)};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const Vec3& b : basis) // a quarter cell in from the faces: none sits on one
          s.add_clump(0, a * rotation * (Vec3(i, j, k) + b + Vec3::Constant(0.25)),
                      Quat::Identity());
  return s;
}

TEST(CellTensor, FaceCentredCubicLatticeGivesItsAnalyticHertzMindlinModuli) {
  Material material;
  material.friction = 0.5; // kt > 0
  const double radius = 1e-3, p0 = 500e3;
  const Specimen s = face_centred_cubic_lattice(3, radius, p0, material);
  const FaceCentredCubic g =
      face_centred_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  StiffnessOptions options;
  options.skin = 1e-5;
  // The contacts' own stress is p0 I: the force per contact and the spacing are the lattice's.
  const Mat3 stress = measure_specimen(s, options.skin).love_weber;
  EXPECT_LT((stress - p0 * Mat3::Identity()).norm(), 1e-9 * p0) << stress;
  const CellTensor t = cell_tensor(s, options);
  EXPECT_EQ(t.contacts, 108u * 12 / 2);
  EXPECT_EQ(t.rattlers_removed, 0);
  const Mat6 expected = g.tensor();
  // Rounding: the overlaps come from inverting Hertz (pow) to ~1e-15. The issue asks for 1 %.
  EXPECT_LT((t.relaxed - expected).norm(), 1e-9 * expected.norm()) << t.relaxed;
  EXPECT_LT((t.affine - expected).norm(), 1e-9 * expected.norm()) << t.affine;
  EXPECT_LT((t.coulomb - expected).norm(), 1e-9 * expected.norm()) << t.coulomb;
  EXPECT_NEAR(engineering_constants(t.relaxed).zener, 2.0 * (g.kn + g.kt) / (g.kn + 3.0 * g.kt),
              1e-9);
}

// A Voigt stiffness (engineering shear strains) in axes turned by `rotation`: C'_ijkl =
// R_ip R_jq R_kr R_ls C_pqrs, where C_ijkl is the Voigt entry of the pairs (ij), (kl).
Mat6 rotated(const Mat6& c, const Mat3& rotation) {
  const auto voigt = [](int i, int j) { return i == j ? i : 6 - i - j; };
  Mat6 out = Mat6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = k; l < 3; ++l) {
          double sum = 0.0;
          for (int p = 0; p < 3; ++p)
            for (int q = 0; q < 3; ++q)
              for (int r = 0; r < 3; ++r)
                for (int t = 0; t < 3; ++t)
                  sum += rotation(i, p) * rotation(j, q) * rotation(k, r) * rotation(l, t) *
                         c(voigt(p, q), voigt(r, t));
          out(voigt(i, j), voigt(k, l)) = sum;
        }
  return out;
}

// The face-centred cubic lattice turned out of its cubic axes, so that its tensor in the cell's
// axes couples normal and shear strains: relaxed = affine = the analytic tensor turned. Its drained
// triaxial probe along z (every contact sticking) then depends on what the cell's shears do: held
// at zero strain, the probe's compliance is that of the normal block alone, (C_nn)^-1; with the
// shear stresses held (shear_stress_control), it is the normal block of the whole compliance
// C^-1. Each against its own analytic answer: G0 with the shear stresses held is 9.7 % below the
// one with the strains held, nu0 0.305 against 0.287. Frictionless, so that the lattice is as
// anisotropic as it gets (Zener ratio 2; with friction 0.5 it is 1.03 and the two G0 differ by
// 1e-4).
TEST(CellTensor, TheTriaxialProbeHoldsTheCellsShearStrainsOrItsShearStresses) {
  Material material;
  material.friction = 0.0; // kt = 0
  const double radius = 1e-3, p0 = 500e3;
  const Mat3 rotation = Eigen::AngleAxisd(0.6, Vec3(1.0, 2.0, 3.0).normalized()).matrix();
  Specimen s = face_centred_cubic_lattice(3, radius, p0, material, rotation);
  FaceCentredCubic g = face_centred_cubic_geometry(s.templates[0].sphere_radii[0], p0, material);
  g.kt = 0.0;
  const Mat6 expected = rotated(g.tensor(), rotation);
  StiffnessOptions options;
  options.skin = 1e-5;
  options.axes = {2};
  const CellTensor t = cell_tensor(s, options);
  EXPECT_EQ(t.contacts, 108u * 12 / 2);
  EXPECT_LT((t.relaxed - expected).norm(), 1e-9 * expected.norm()) << t.relaxed;
  const auto probe = [](const Mat3& compliance) {
    const double lateral = 0.5 * (compliance(0, 2) + compliance(1, 2));
    return std::pair{1.0 / (2.0 * (compliance(2, 2) - lateral)), -lateral / compliance(2, 2)};
  };
  const auto held_strains = probe(expected.topLeftCorner<3, 3>().inverse());
  const auto held_stresses = probe(expected.inverse().topLeftCorner<3, 3>());
  ASSERT_GT(std::abs(held_stresses.first / held_strains.first - 1.0), 0.01);
  for (const bool control : {false, true}) {
    s.cell->shear_stress_control = control;
    const StiffnessReport r = stiffness_report(s, options);
    EXPECT_EQ(r.free_shears, control);
    const auto [g0, nu0] = control ? held_stresses : held_strains;
    // Rounding, as for the tensor.
    EXPECT_NEAR(r.axes[0].no_slip.g0 / g0, 1.0, 1e-9) << control;
    EXPECT_NEAR(r.axes[0].no_slip.nu0, nu0, 1e-9) << control;
  }
}

TEST(CellTensor, AWalledSpecimenIsRefused) {
  const Specimen s = test::simple_cubic_lattice(3, 3, 3, 1e-3, 500e3, Material{});
  EXPECT_THROW(cell_tensor(s, StiffnessOptions{}), RunError);
}

} // namespace
} // namespace g0lab::linear
