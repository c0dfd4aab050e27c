// How each wall moves: held, servo-controlled to a target stress, or at a prescribed speed.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <array>

namespace g0lab {

enum class WallMode { fixed, servo, velocity };

struct WallDrive {
  WallMode mode = WallMode::fixed;
  double target_stress = 0.0; // Pa, compressive, for servo walls
  double inward_speed = 0.0;  // m/s, for prescribed walls (positive closes the box)
};

// Servo law (DESIGN.md section 2): inward speed = g (F_target - F_measured), g = gain /
// (K_wall dt), capped at max_strain_rate * L / 2 so the two walls of an axis together strain
// the box at most at max_strain_rate. While a wall carries less than approach_stress_fraction
// of its target the packing is not jammed and the cap is approach_strain_rate instead: the
// gas-like approach needs no quasi-static rate and would otherwise dominate the run.
struct ServoSettings {
  double gain = 0.1;                  // dimensionless alpha_servo
  double max_strain_rate = 5.0;       // 1/s, loaded walls
  double approach_strain_rate = 50.0; // 1/s, walls below approach_stress_fraction of target
  double approach_stress_fraction = 0.05;
};

using WallDrives = std::array<WallDrive, 6>;

WallDrives servo_all(double stress);

// The largest inward or outward speed of a servo wall that carries wall.force against
// target_force (N): the approach or the loaded cap of `servo`.
double servo_speed_cap(const WallBox& box, const Wall& wall, double target_force,
                       const ServoSettings& servo);

// Sets each wall's velocity from its drive and moves it over dt.
void drive_walls(WallBox& box, const WallDrives& drives, const ServoSettings& servo, double dt);

} // namespace g0lab
