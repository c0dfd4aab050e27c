#include "g0lab/boundary/cell_drive.hpp"

#include <algorithm>
#include <stdexcept>

namespace g0lab {

double cell_strain_rate(const PeriodicCell& cell, const WallDrives& drives,
                        const ServoSettings& servo, int axis, double dt) {
  const WallDrive &lower = drives[2 * axis], &upper = drives[2 * axis + 1];
  if (lower.mode != upper.mode)
    throw std::logic_error("a periodic cell's axis takes one drive for both of its walls");
  switch (lower.mode) {
  case WallMode::fixed:
    return 0.0;
  case WallMode::velocity:
    return -(lower.inward_speed + upper.inward_speed) / cell.h(axis, axis);
  case WallMode::servo:
    break;
  }
  if (lower.target_stress != upper.target_stress)
    throw std::logic_error("a periodic cell's axis takes one target stress");
  const double target = lower.target_stress, stress = cell.stress(axis, axis);
  const bool approach = stress < servo.approach_stress_fraction * target;
  const double cap = approach ? servo.approach_strain_rate : servo.max_strain_rate;
  const double stiffness = cell.stiffness[axis];
  // Compression positive: a stress below the target shortens the axis (a negative rate).
  const double rate = stiffness > 0.0 ? -servo.gain * (target - stress) / (stiffness * dt)
                                      : (stress < target ? -cap : cap);
  return std::clamp(rate, -cap, cap);
}

void drive_cell(Specimen& specimen, const WallDrives& drives, const CellDrive& cell_drive,
                const ServoSettings& servo, double dt) {
  PeriodicCell& cell = *specimen.cell;
  cell.h += cell.h_rate * dt;
  Mat3 gradient = cell_drive.shear;
  for (int a = 0; a < 3; ++a)
    gradient(a, a) = cell_strain_rate(cell, drives, servo, a, dt);
  const Mat3 h_rate = gradient * cell.h;
  // The affine velocity of a clump at reduced coordinates s is h_rate s.
  const Mat3 change = (h_rate - cell.h_rate) * cell.h.inverse();
  cell.h_rate = h_rate;
  if (change.isZero(0.0))
    return;
  auto& c = specimen.clumps;
  for (std::size_t k = 0; k < c.size(); ++k)
    c.velocity[k] += change * (c.position[k] - cell.origin);
}

} // namespace g0lab
