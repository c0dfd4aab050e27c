// Simple cubic lattice of equal spheres between the six walls, in exact static equilibrium at
// isotropic pressure p0, and its analytical small-strain response. The reference answer shared by
// the linear-response test and the dynamic-probe test; self-contained (Hertz is written out here,
// not taken from contact/hertz_mindlin.hpp, so the answer is independent of the code under test).
#pragma once

#include "g0lab/shape/clump_template.hpp"
#include "g0lab/state/specimen.hpp"

#include <array>
#include <cmath>

namespace g0lab::test {

// Geometry of the lattice, per axis a (0 = x, 1 = y, 2 = z; b and c are the other two).
// Every chain along a carries the same force F_a, chosen so that the walls normal to a measure
// exactly p0: F_a = p0 L_b L_c / (n_b n_c). Overlaps invert Hertz, F = (4/3) E* sqrt(R*) d^1.5,
// with R* = r/2 between spheres and R* = r at a wall; the centre spacing is s_a = 2r - d_ss and
// the walls sit r - d_sw beyond the outer centres, so L_a = (n_a - 1) s_a + 2 (r - d_sw).
// (Walls at exactly half a spacing would need d_sw = d_ss / 2, which Hertz does not give, so
// F_a = p0 s_a^2 only up to O(d / r); F_a and L_a are found together by fixed-point iteration.)
struct SimpleCubicGeometry {
  std::array<int, 3> count{};
  double radius = 0.0;
  std::array<double, 3> chain_force{};      // N
  std::array<double, 3> sphere_overlap{};   // sphere-sphere, m
  std::array<double, 3> wall_overlap{};     // sphere-wall, m
  std::array<double, 3> spacing{};          // centre spacing, m
  std::array<double, 3> length{};           // box length, m
  std::array<double, 3> sphere_stiffness{}; // sphere-sphere kn = 2 E* sqrt(R* d), N/m
  std::array<double, 3> wall_stiffness{};   // sphere-wall kn, N/m

  int chains(int a) const { return count[(a + 1) % 3] * count[(a + 2) % 3]; }
  double area(int a) const { return length[(a + 1) % 3] * length[(a + 2) % 3]; }
  // One chain along a: (n_a - 1) sphere-sphere springs and 2 sphere-wall springs in series.
  double chain_stiffness(int a) const {
    return 1.0 / ((count[a] - 1) / sphere_stiffness[a] + 2.0 / wall_stiffness[a]);
  }
  // d_sigma_a / d_eps_a of the chains alone: the walls' force n_b n_c k_a dL over the face area
  // L_b L_c, per strain dL / L_a.
  double chain_modulus(int a) const { return chains(a) * chain_stiffness(a) * length[a] / area(a); }
};

inline SimpleCubicGeometry simple_cubic_geometry(int nx, int ny, int nz, double radius, double p0,
                                                 const Material& material) {
  SimpleCubicGeometry g;
  g.count = {nx, ny, nz};
  g.radius = radius;
  const double e_star = material.shear_modulus / (1.0 - material.poisson_ratio);
  const auto overlap = [&](double force, double r_star) {
    return std::pow(3.0 * force / (4.0 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
  };
  for (int a = 0; a < 3; ++a)
    g.length[a] = 2.0 * radius * g.count[a];
  // The lengths depend on the forces only through overlaps of O(1e-3 r): converges in a few steps.
  for (int iteration = 0; iteration < 100; ++iteration) {
    std::array<double, 3> next{};
    for (int a = 0; a < 3; ++a) {
      g.chain_force[a] = p0 * g.area(a) / g.chains(a);
      g.sphere_overlap[a] = overlap(g.chain_force[a], 0.5 * radius);
      g.wall_overlap[a] = overlap(g.chain_force[a], radius);
      g.spacing[a] = 2.0 * radius - g.sphere_overlap[a];
      next[a] = (g.count[a] - 1) * g.spacing[a] + 2.0 * (radius - g.wall_overlap[a]);
    }
    const bool same = next == g.length;
    g.length = next;
    if (same)
      break;
  }
  for (int a = 0; a < 3; ++a) {
    g.sphere_stiffness[a] = 2.0 * e_star * std::sqrt(0.5 * radius * g.sphere_overlap[a]);
    g.wall_stiffness[a] = 2.0 * e_star * std::sqrt(radius * g.wall_overlap[a]);
  }
  return g;
}

// nx x ny x nz spheres of `radius` (template collinear_template(1.0, 1, radius)) in the box
// [0, L_x] x [0, L_y] x [0, L_z], every contact at exactly its equilibrium overlap, spheres at
// rest, no tangential history; the walls' measured force, stiffness and contact count are filled
// in, so box.stress(a) = p0 before any force evaluation.
inline Specimen simple_cubic_lattice(int nx, int ny, int nz, double radius, double p0,
                                     const Material& material) {
  Specimen s;
  s.material = material;
  s.templates.push_back(shape::collinear_template(1.0, 1, radius));
  const SimpleCubicGeometry g =
      simple_cubic_geometry(nx, ny, nz, s.templates[0].sphere_radii[0], p0, material);
  s.box = WallBox::cube(Vec3::Zero(), Vec3(g.length[0], g.length[1], g.length[2]));
  const auto centre = [&](int a, int i) { return g.radius - g.wall_overlap[a] + i * g.spacing[a]; };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        s.add_clump(0, Vec3(centre(0, i), centre(1, j), centre(2, k)), Quat::Identity());
  for (int a = 0; a < 3; ++a)
    for (Wall* wall : {&s.box.lower(a), &s.box.upper(a)}) {
      wall->force = g.chains(a) * g.chain_force[a];
      wall->stiffness = g.chains(a) * g.wall_stiffness[a];
      wall->contacts = g.chains(a);
    }
  return s;
}

// Analytical G0 of the drained probe along `axis` (default z) of simple_cubic_lattice(...): the
// chains along the axis compress, those across it carry no increment (no Poisson coupling in a
// simple cubic packing, so nu0 = 0 and the lateral walls do not move), and
// G0 = (d_sigma1 / 2) / eps1 with d_sigma1 = n_b n_c k_chain dL / (L_b L_c), eps1 = dL / L_axis.
inline double simple_cubic_g0(int nx, int ny, int nz, double radius, double p0,
                              const Material& material, int axis = 2) {
  const double r = shape::collinear_template(1.0, 1, radius).sphere_radii[0];
  return 0.5 * simple_cubic_geometry(nx, ny, nz, r, p0, material).chain_modulus(axis);
}

// The same lattice in a periodic cell: n_x x n_y x n_z spheres, each chain closing on itself
// across the faces, so that every contact is sphere-sphere. At pressure p0 a chain along a
// carries F = p0 s_b s_c and the spacing is s = 2 r - d(F) (isotropic: one spacing); the cell's
// Love-Weber stress is p0 I exactly, and the probe along an axis sees its chains' springs in
// series, G0 = (1/2) k_ss / s.
// Simple shear in a plane of two lattice axes (x_a moving with x_b), every normal stress held:
// the chains along b shear by gamma s at each contact, and every sphere turns so that the chains
// along a take half of it (zero torque on each: the tangential displacements gamma s / 2 of both
// contact sets are equal), so the Mindlin springs (kt = 8 G* a) store kt (gamma s / 2)^2 per
// sphere, G_t = kt / (2 s). The normal forces F = p0 s^2 of the chains along b turn with them by
// gamma and add -p0 to the shear stress (Love-Weber: tau = -F gamma s / s^3): G_ab = G_t - p0.
struct PeriodicSimpleCubic {
  double spacing = 0.0, force = 0.0, stiffness = 0.0; // m, N, N/m (sphere-sphere kn)
  double shear_stiffness = 0.0;                       // N/m, Mindlin kt of each contact
  double pressure = 0.0;                              // Pa
  double g0() const { return 0.5 * stiffness / spacing; }
  double simple_shear_g() const { return 0.5 * shear_stiffness / spacing - pressure; }
};

// Touching equal spheres of radius r whose every contact carries F = share p0 s^2 (1 for a simple
// cubic lattice): the centre spacing s = 2 r - delta with Hertz's delta(F) (R* = r / 2), found
// with F by fixed-point iteration, and each contact's Hertz kn = 2 E* sqrt(R* delta) and Mindlin
// kt = 8 G* sqrt(R* delta).
struct LatticeContacts {
  double spacing = 0.0, force = 0.0, stiffness = 0.0, shear_stiffness = 0.0; // m, N, N/m, N/m
};
inline LatticeContacts lattice_contacts(double radius, double p0, double share,
                                        const Material& material) {
  const double e_star = material.shear_modulus / (1.0 - material.poisson_ratio);
  LatticeContacts g;
  g.spacing = 2.0 * radius;
  double overlap = 0.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    g.force = p0 * g.spacing * g.spacing * share;
    overlap = std::pow(3.0 * g.force / (4.0 * e_star * std::sqrt(0.5 * radius)), 2.0 / 3.0);
    const double next = 2.0 * radius - overlap;
    const bool same = next == g.spacing;
    g.spacing = next;
    if (same)
      break;
  }
  g.force = p0 * g.spacing * g.spacing * share;
  g.stiffness = 2.0 * e_star * std::sqrt(0.5 * radius * overlap);
  const double g_star = material.shear_modulus / (2.0 * (2.0 - material.poisson_ratio));
  g.shear_stiffness = 8.0 * g_star * std::sqrt(0.5 * radius * overlap);
  return g;
}

inline PeriodicSimpleCubic periodic_simple_cubic_geometry(double radius, double p0,
                                                          const Material& material) {
  const LatticeContacts c = lattice_contacts(radius, p0, 1.0, material);
  PeriodicSimpleCubic g;
  g.spacing = c.spacing;
  g.force = c.force;
  g.stiffness = c.stiffness;
  g.shear_stiffness = c.shear_stiffness;
  g.pressure = p0;
  return g;
}

// A specimen of single-sphere clumps of `radius` (collinear_template(1.0, 1, radius)) with no
// walls and no clumps yet, for a periodic lattice.
inline Specimen periodic_sphere_specimen(double radius, const Material& material) {
  Specimen s;
  s.material = material;
  s.templates.push_back(shape::collinear_template(1.0, 1, radius));
  for (Wall& wall : s.box.walls)
    wall.active = false;
  return s;
}

inline Specimen periodic_simple_cubic_lattice(int nx, int ny, int nz, double radius, double p0,
                                              const Material& material) {
  Specimen s = periodic_sphere_specimen(radius, material);
  const double r = s.templates[0].sphere_radii[0];
  const PeriodicSimpleCubic g = periodic_simple_cubic_geometry(r, p0, material);
  PeriodicCell cell;
  cell.h = Vec3(nx, ny, nz).asDiagonal();
  cell.h *= g.spacing;
  s.cell = cell;
  // Centres half a spacing in from the origin's faces: the chains cross every face.
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        s.add_clump(0, g.spacing * Vec3(i + 0.5, j + 0.5, k + 0.5), Quat::Identity());
  return s;
}

} // namespace g0lab::test
