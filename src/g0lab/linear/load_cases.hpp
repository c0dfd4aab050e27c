// Load cases of the probe and of uniaxial strain: the wall box, the walls' prescribed strains and
// constant-stress conditions, and the stress and strain increments of a solution.
#pragma once

#include "g0lab/linear/cholesky_factor.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

// The box as the walls measure it, or a periodic cell (its six DOFs the strain in Voigt order,
// tension positive, whose generalised forces are the volume times the stress increments).
struct Boundary {
  bool periodic = false;
  // Periodic: the cell's shears stress-controlled (PeriodicCell::shear_stress_control), so that
  // a triaxial probe holds their stresses rather than their strains.
  bool free_shears = false;
  double volume = 0.0; // of the cell
  std::array<double, 3> length{}, area{}, stress{};
  std::array<double, 3> shear_stress{}; // periodic: yz, xz, xy, of the contacts as `stress`
  std::array<double, 6> inward{};
};

Boundary boundary(const Specimen& s, const Network& net) {
  Boundary b;
  if (s.cell) {
    // The contacts' own (static Love-Weber) stress, compression positive: sum of F1 l per axis.
    b.periodic = true;
    b.free_shears = s.cell->shear_stress_control;
    b.volume = s.cell->volume();
    for (const Contact& c : net.contacts) {
      const Vec3 f1 = c.shear - c.fn * c.normal, l = c.arm1 - c.arm2;
      for (int a = 0; a < 3; ++a) {
        const int p = (a + 1) % 3, q = (a + 2) % 3; // Voigt 3 + a: the shear of axes p and q
        b.stress[a] -= f1[a] * l[a] / b.volume;
        b.shear_stress[a] -= 0.5 * (f1[p] * l[q] + f1[q] * l[p]) / b.volume;
      }
    }
    b.inward.fill(1.0);
    return b;
  }
  for (int a = 0; a < 3; ++a) {
    b.length[a] = s.box.length(a);
    b.area[a] = s.box.area(a);
    b.stress[a] = 0.5 * (net.wall_force[2 * a] + net.wall_force[2 * a + 1]) / b.area[a];
  }
  for (int w = 0; w < 6; ++w)
    b.inward[w] = s.box.walls[w].inward_sign();
  return b;
}

// Triaxial: the axial walls move in by strain * L / 2 each, each lateral pair keeps its stress
// (lower wall fixed: the assembly may translate freely between two force-controlled walls).
// Uniaxial: the axial walls move, the other four stay. In a periodic cell the strain component
// `axis` (0-5, Voigt) is -strain (compression positive, as the walls'), the others held at zero
// but, in the triaxial case, the two lateral normal strains, which keep their stresses, and, in
// a cell whose shears are stress-controlled (Boundary::free_shears), the three shear strains,
// which keep theirs.
struct LoadCase {
  int axis;
  bool triaxial;
  auto operator<=>(const LoadCase&) const = default;
};

Vec6 strain_row(int axis, const Boundary& b) {
  Vec6 r = Vec6::Zero();
  r[2 * axis] = 1.0 / b.length[axis];
  r[2 * axis + 1] = -1.0 / b.length[axis];
  return r;
}

// The walls' conditions in a load case: the displacements of the walls that are moved or held,
// and for each free wall (the upper lateral walls of the triaxial probe) its constant-stress
// condition inward F + prestress_row . w = 0 on its generalised force F and the wall
// displacements w (the compressive force increment is the stress times the area increment, which
// counts only with prestress).
struct WallConditions {
  Vec6 prescribed = Vec6::Zero(); // zero on the free walls
  std::vector<int> free;
  std::vector<Vec6> prestress_row; // per free wall
};

// `wall_stiffness`: a diagonal entry that is not positive marks a wall without load-bearing
// contacts, which cannot be held at constant stress.
WallConditions wall_conditions(const Mat6& wall_stiffness, const LoadCase& load, double strain,
                               bool prestress, const Boundary& b) {
  WallConditions c;
  if (b.periodic) {
    // A free strain keeps its Cauchy stress: the virial's increment F less sigma dV, i.e.
    // F + sigma_compressive V (e_xx + e_yy + e_zz) = 0 with the geometric stiffness.
    c.prescribed[load.axis] = -strain;
    if (!load.triaxial)
      return c;
    std::vector<int> free = {(load.axis + 1) % 3, (load.axis + 2) % 3};
    if (b.free_shears)
      free.insert(free.end(), {3, 4, 5});
    for (int j : free) {
      if (wall_stiffness(j, j) <= 0.0)
        throw RunError(fmt::format("stiffness: no load-bearing contact resists the cell's {} "
                                   "strain, so the {} probe's stress there is undetermined",
                                   voigt_name(j), axis_name(load.axis)));
      Vec6 row = Vec6::Zero();
      if (prestress)
        row.head<3>().setConstant((j < 3 ? b.stress[j] : b.shear_stress[j - 3]) * b.volume);
      c.free.push_back(j);
      c.prestress_row.push_back(row);
    }
    return c;
  }
  const double h = 0.5 * strain * b.length[load.axis];
  for (int w = 0; w < 6; ++w) {
    const int axis = w / 2;
    const bool lower = w % 2 == 0;
    if (axis == load.axis)
      c.prescribed[w] = lower ? h : -h;
    if (axis == load.axis || !load.triaxial || lower)
      continue;
    if (wall_stiffness(w, w) <= 0.0)
      throw RunError(fmt::format("stiffness: the {} wall touches no load-bearing clump, so the "
                                 "constant-stress boundary of the {} probe is undetermined",
                                 wall_name(w), axis_name(load.axis)));
    Vec6 row = Vec6::Zero();
    if (prestress)
      for (int a = 0; a < 3; ++a)
        if (a != axis)
          row += b.stress[axis] * b.area[axis] * strain_row(a, b);
    c.free.push_back(w);
    c.prestress_row.push_back(row);
  }
  return c;
}

// The wall displacements of a load case on the condensed wall stiffness s (generalised wall
// forces s w with the particles in equilibrium).
Vec6 wall_displacements(const Mat6& s, const WallConditions& c, const Boundary& b) {
  Mat6 a = Mat6::Identity();
  Vec6 rhs = c.prescribed;
  for (std::size_t i = 0; i < c.free.size(); ++i) {
    const int w = c.free[i];
    a.row(w) = b.inward[w] * s.row(w) + c.prestress_row[i].transpose();
  }
  return a.fullPivLu().solve(rhs);
}

struct Increment {
  Vec3 strain, stress; // compression positive
};

// The increments of the box's strain and stress for the wall displacements w and the generalised
// wall forces f.
Increment increments(const Vec6& w, const Vec6& f, bool prestress, const Boundary& b) {
  Increment inc;
  if (b.periodic) {
    // Cauchy: the virial's increment over V, less sigma dV / V = sigma tr(e).
    inc.strain = -w.head<3>();
    inc.stress = -f.head<3>() / b.volume;
    if (prestress)
      for (int a = 0; a < 3; ++a)
        inc.stress[a] += b.stress[a] * inc.strain.sum();
    return inc;
  }
  for (int a = 0; a < 3; ++a) {
    inc.strain[a] = strain_row(a, b).dot(w);
    inc.stress[a] =
        0.5 * (b.inward[2 * a] * f[2 * a] + b.inward[2 * a + 1] * f[2 * a + 1]) / b.area[a];
  }
  // d(F / A) = dF / A - sigma dA / A with dA / A = -(the two other strains).
  if (prestress)
    for (int a = 0; a < 3; ++a)
      inc.stress[a] += b.stress[a] * (inc.strain.sum() - inc.strain[a]);
  return inc;
}

} // namespace
} // namespace g0lab::linear
