// Structure-of-arrays storage of clumps, subspheres and walls: the whole mechanical state.
#pragma once

#include "g0lab/core/types.hpp"
#include "g0lab/shape/clump_template.hpp"
#include "g0lab/state/material.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace g0lab {

// Rigid clumps. Velocities are leapfrog half-step values v(t - dt/2); angular velocity is in
// the world frame. Inertia is the body-frame principal inertia (already density-scaled).
struct ClumpArrays {
  std::vector<Vec3> position;
  std::vector<Quat> orientation;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;  // net force of the last force evaluation (before damping)
  std::vector<Vec3> torque; // net torque about the centroid, world frame
  std::vector<double> mass;
  std::vector<Vec3> inertia;
  std::vector<double> inverse_mass; // the stepper multiplies: no division per step
  std::vector<Vec3> inverse_inertia;
  std::vector<int> template_id;
  // 1 for a single centred sphere: it looks the same in every orientation, so its orientation
  // carries no physics and the stepper does not integrate it (its spin it does).
  std::vector<std::uint8_t> is_sphere;
  // The body axis on which every subsphere centre lies (each protocol clump's long axis x), or
  // -1: such a clump's subspheres are placed along one column of its rotation.
  std::vector<std::int8_t> line_axis;
  std::vector<int> first_sphere; // subspheres of clump c are first_sphere[c] .. first_sphere[c+1]-1
  // The clump's number when it was added (generated): it stays with the clump when the stepper
  // renumbers the clumps in cell order (Specimen::reorder_clumps), so that a clump can be followed
  // from one stored state to another (specimen files, the clump_id of specimen.vtu).
  std::vector<int> id;

  std::size_t size() const { return position.size(); }
};

// Subspheres: geometry relative to their clump, plus world positions refreshed every step.
struct SphereArrays {
  std::vector<int> clump;
  std::vector<Vec3> body_offset; // centre in the clump's body frame
  std::vector<double> radius;
  std::vector<Vec3> position; // world centre
  std::vector<Vec3> arm;      // world centre minus clump centroid

  std::size_t size() const { return clump.size(); }
};

// One rigid planar wall of the box, normal to `axis`, facing inward. Walls are bodies: their
// position is driven (servo or prescribed velocity) and their contact force is measured.
struct Wall {
  int axis = 0;           // 0 = x, 1 = y, 2 = z
  int side = -1;          // -1: lower wall (inward normal +axis), +1: upper wall (normal -axis)
  double position = 0.0;  // coordinate of the plane along `axis`
  double velocity = 0.0;  // along +axis
  bool active = true;     // inactive walls exert no force (the open top of a pour)
  double force = 0.0;     // measured compressive normal force on the wall, N
  double stiffness = 0.0; // sum of contact normal stiffnesses on the wall, N/m
  int contacts = 0;

  double inward_sign() const { return side < 0 ? 1.0 : -1.0; }
};

// The six walls, ordered x-, x+, y-, y+, z-, z+.
struct WallBox {
  std::array<Wall, 6> walls;

  static WallBox cube(const Vec3& lower, const Vec3& upper);
  Wall& lower(int axis) { return walls[2 * axis]; }
  Wall& upper(int axis) { return walls[2 * axis + 1]; }
  const Wall& lower(int axis) const { return walls[2 * axis]; }
  const Wall& upper(int axis) const { return walls[2 * axis + 1]; }
  double length(int axis) const { return upper(axis).position - lower(axis).position; }
  double volume() const { return length(0) * length(1) * length(2); }
  double area(int axis) const { return length((axis + 1) % 3) * length((axis + 2) % 3); }
  // Compressive normal stress on the two walls normal to `axis` (mean of both walls), Pa.
  double stress(int axis) const {
    return 0.5 * (lower(axis).force + upper(axis).force) / area(axis);
  }
};

// A periodic cell: the parallelepiped origin + h s, s in [0, 1)^3, deforming homogeneously at
// dh/dt = h_rate. A particle at x has an image at x + h n for every integer n; the image of a
// clump moves at v + h_rate n. The columns of h are the edge vectors, so that a triclinic
// (sheared) cell is one more matrix, not a special case.
struct PeriodicCell {
  Mat3 h = Mat3::Identity();
  Vec3 origin = Vec3::Zero();
  Mat3 h_rate = Mat3::Zero();
  // How the cell's three shears are driven where a stage does not prescribe them: held at zero
  // strain rate (false), or servo-controlled to zero shear stress (true; boundary/cell_drive.hpp),
  // which lets a packing shed the shear stress that its fabric builds.
  bool shear_stress_control = false;

  // The image codes of the neighbour list: n in {-1, 0, 1}^3 as (n0 + 1) + 3 (n1 + 1) + 9 (n2 + 1),
  // so that one byte names the image and no_image (13) is n = 0.
  static constexpr int images = 27, no_image = 13;
  static Vec3 lattice(int code) { return Vec3(code % 3 - 1, code / 3 % 3 - 1, code / 9 - 1); }
  static int image_code(int n0, int n1, int n2) { return (n0 + 1) + 3 * (n1 + 1) + 9 * (n2 + 1); }
  Vec3 shift(int code) const { return h * lattice(code); }
  Vec3 shift_rate(int code) const { return h_rate * lattice(code); }
  double volume() const { return std::abs(h.determinant()); }
  // The velocity gradient L = h_rate h^-1 of the homogeneous flow: a point at x moves with the
  // cell at L (x - origin), which is h_rate s for its reduced coordinates s.
  Mat3 velocity_gradient() const { return h_rate * h.inverse(); }

  // Measured by the contact forces (ContactForces), like a wall's force, and stored with the
  // cell: the Love-Weber stress of the contacts with its dynamic term (compressive positive, Pa;
  // the symmetric part), that dynamic term (1 / V) sum m v' v'^T of the velocities relative to
  // the flow, and per axis a the affine normal stiffness (1 / V) sum kn (n_a l_a)^2 (Pa), by
  // which the cell's servo divides (boundary/cell_drive.hpp). The normal stresses are measured
  // at every step, the rest on the steps of ContactForces::full_cell_step.
  Mat3 stress = Mat3::Zero();
  Mat3 dynamic_stress = Mat3::Zero();
  Vec3 stiffness = Vec3::Zero();
};

// Tangential contact history: one record per touching pair. Owned while stepping by the
// neighbour list; this flat copy is what specimen files store and what a new list starts from.
struct PairHistory {
  std::vector<std::array<int, 2>> pair; // subsphere indices i < j
  std::vector<Vec3> shear;              // tangential force on i, world frame
};
struct WallHistory {
  std::vector<std::array<int, 2>> pair; // subsphere index, wall index
  std::vector<Vec3> shear;              // tangential force on the subsphere
};

struct Specimen {
  Material material;
  std::vector<shape::ClumpTemplate> templates;
  ClumpArrays clumps;
  SphereArrays spheres;
  WallBox box;
  // Set: the specimen is periodic in this cell, and the box's walls take no part in contacts.
  // An optional rather than a flag beside a default cell, so that a walled specimen carries no
  // cell that could be read by mistake.
  std::optional<PeriodicCell> cell;
  Vec3 gravity = Vec3::Zero();
  bool rotation_locked = false;
  double time = 0.0;
  std::int64_t step = 0;
  PairHistory pair_history;
  WallHistory wall_history;

  // Appends a clump of template `template_id` at rest; keeps sphere arrays in sync.
  void add_clump(int template_id, const Vec3& position, const Quat& orientation);
  // World positions and arms of all subspheres from the clump poses.
  void update_sphere_positions();
  // The same for the subspheres of clump c (a single centred sphere needs no rotation).
  void place_spheres(int c) {
    const int first = clumps.first_sphere[c], last = clumps.first_sphere[c + 1];
    const Vec3 centre = clumps.position[c];
    if (clumps.is_sphere[c]) {
      spheres.position[first] = centre;
      return;
    }
    const Mat3 rotation = clumps.orientation[c].toRotationMatrix();
    if (const int axis = clumps.line_axis[c]; axis >= 0) {
      // The full product's other two terms are exact zeros: the same bits, a third of the work.
      const Vec3 along = rotation.col(axis);
      for (int s = first; s < last; ++s) {
        // From a local: read back from arm[], which may alias position[], each stored arm
        // would stall the next load on store forwarding.
        const Vec3 arm = along * spheres.body_offset[s][axis];
        spheres.arm[s] = arm;
        spheres.position[s] = centre + arm;
      }
      return;
    }
    for (int s = first; s < last; ++s) {
      const Vec3 arm = rotation * spheres.body_offset[s];
      spheres.arm[s] = arm;
      spheres.position[s] = centre + arm;
    }
  }
  // Renumbers the clumps: clump k becomes old clump order[k] (a permutation), its subspheres with
  // it in their order, and the stored contact history follows (a pair whose subspheres change
  // places is stored the other way round, its shear, the force on the first, negated). Returns
  // each old subsphere's new index. The physics is the same; sums over contacts take another
  // order, so the bits of a run that renumbers are not those of one that does not.
  std::vector<int> reorder_clumps(const std::vector<int>& order);
  // Recomputes mass and inertia of every clump from its template, density and density scaling.
  void update_mass_properties();
  // Total solid volume of the clumps (union volumes), m^3.
  double solid_volume() const;
  // The compressive normal stress along `axis` that the boundary carries (Pa): the mean of the
  // axis's two walls, or in a periodic cell its measured stress.
  double boundary_stress(int axis) const {
    return cell ? cell->stress(axis, axis) : box.stress(axis);
  }
  // The specimen's length along `axis`: between its walls, or the cell's edge h_aa.
  double boundary_length(int axis) const { return cell ? cell->h(axis, axis) : box.length(axis); }
  // The volume the specimen fills: its box's, or its periodic cell's.
  double volume() const { return cell ? cell->volume() : box.volume(); }
  double void_ratio() const { return volume() / solid_volume() - 1.0; }
};

} // namespace g0lab
