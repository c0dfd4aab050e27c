// How a periodic cell deforms: the walls' drives read as its three normal strain rates, and
// shear rates set directly.
#pragma once

#include "g0lab/boundary/wall_drive.hpp"

namespace g0lab {

// The stage's wall drives (servo to a stress, prescribed speed, fixed) applied to a periodic
// cell, so that every protocol stage drives either boundary with the same drives: axis a follows
// the drives of its walls 2a and 2a + 1.
//   servo: the normal strain rate -gain (sigma_target - sigma_aa) / (C_a dt), C_a the cell's
//          affine stiffness (PeriodicCell::stiffness), capped as the walls' speed is: a rate of
//          max_strain_rate loaded, approach_strain_rate below approach_stress_fraction of the
//          target; both walls of an axis must be servo walls with one target;
//   velocity: the two walls' inward speeds as the rate -(v_lower + v_upper) / L_a;
//   fixed: no normal strain rate.
// `shear` holds the off-diagonal velocity gradient (1/s; simple-shear probes), zero by default.
// A pair of axes whose two entries are zero is held at zero shear strain rate, or, in a cell with
// shear_stress_control, servo-controlled to zero shear stress (cell_shear_rate).
struct CellDrive {
  Mat3 shear = Mat3::Zero();
};

// After a step (clumps and cell moved with the rates set at the previous one): advances h over
// dt at its present rate, sets the velocity gradient of the next step from the stress measured at
// this one, and gives every clump the change of its affine velocity, (h_rate' - h_rate) s, so
// that the packing follows its cell's flow rather than waiting for the faces to push it.
// `shear_interval`: the shear stresses are summed every so many steps
// (ContactForces::full_cell_interval) and hold in between, so that the shear servo's rate, set
// at every step from the last sum, holds over the interval too.
void drive_cell(Specimen& specimen, const WallDrives& drives, const CellDrive& cell_drive,
                const ServoSettings& servo, double dt, int shear_interval);

// The servo's rate L_ab (a < b, 1/s) that over `interval` steps moves the cell's shear stress
// sigma_ab by gain of the way to zero: gain sigma_ab / (C_ab interval dt), capped at
// max_strain_rate. C_ab is the affine shear stiffness of an isotropic fabric with the cell's
// normal stiffnesses, (C_a + C_b) / 2 (1/3 + kt / (2 kn)), kt / kn = 2 (1 - nu) / (2 - nu) of
// Hertz-Mindlin: over random contact directions, a shear gamma_ab moves sigma_ab by
// (1/V) sum |l|^2 (kn / 15 + kt / 10) gamma where C_a is (1/V) sum kn |l|^2 / 5. No contact
// stiffness, no rate.
double cell_shear_rate(const PeriodicCell& cell, double poisson_ratio, const ServoSettings& servo,
                       int a, int b, double dt, int interval);

// The normal strain rate of axis a that the drives of its walls ask of the cell (1/s).
double cell_strain_rate(const PeriodicCell& cell, const WallDrives& drives,
                        const ServoSettings& servo, int axis, double dt);

} // namespace g0lab
