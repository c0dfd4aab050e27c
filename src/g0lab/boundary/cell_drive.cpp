#include "g0lab/boundary/cell_drive.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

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

double cell_shear_rate(const PeriodicCell& cell, double poisson_ratio, const ServoSettings& servo,
                       int a, int b, double dt, int interval) {
  const double kt_over_kn = 2.0 * (1.0 - poisson_ratio) / (2.0 - poisson_ratio);
  const double stiffness =
      0.5 * (cell.stiffness[a] + cell.stiffness[b]) * (1.0 / 3.0 + 0.5 * kt_over_kn);
  if (!(stiffness > 0.0))
    return 0.0;
  // Compression positive: L_ab > 0 lowers sigma_ab.
  const double rate = servo.gain * cell.stress(a, b) / (stiffness * interval * dt);
  return std::clamp(rate, -servo.max_strain_rate, servo.max_strain_rate);
}

void drive_cell(Specimen& specimen, const WallDrives& drives, const CellDrive& cell_drive,
                const ServoSettings& servo, double dt, int shear_interval) {
  PeriodicCell& cell = *specimen.cell;
  cell.h += cell.h_rate * dt;
  Mat3 gradient = cell_drive.shear;
  for (int a = 0; a < 3; ++a)
    gradient(a, a) = cell_strain_rate(cell, drives, servo, a, dt);
  if (cell.shear_stress_control)
    for (auto [a, b] : {std::pair{1, 2}, {0, 2}, {0, 1}})
      if (cell_drive.shear(a, b) == 0.0 && cell_drive.shear(b, a) == 0.0)
        gradient(a, b) =
            cell_shear_rate(cell, specimen.material.poisson_ratio, servo, a, b, dt, shear_interval);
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
