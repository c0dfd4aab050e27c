#include "g0lab/boundary/wall_drive.hpp"

#include <algorithm>

namespace g0lab {

WallDrives servo_all(double stress) {
  WallDrives d;
  d.fill(WallDrive{WallMode::servo, stress, 0.0});
  return d;
}

double servo_speed_cap(const WallBox& box, const Wall& wall, double target_force,
                       const ServoSettings& servo) {
  const bool approach = wall.force < servo.approach_stress_fraction * target_force;
  const double rate = approach ? servo.approach_strain_rate : servo.max_strain_rate;
  return 0.5 * rate * box.length(wall.axis);
}

void drive_walls(WallBox& box, const WallDrives& drives, const ServoSettings& servo, double dt) {
  for (int w = 0; w < 6; ++w) {
    Wall& wall = box.walls[w];
    const WallDrive& drive = drives[w];
    double inward = 0.0;
    if (drive.mode == WallMode::velocity) {
      inward = drive.inward_speed;
    } else if (drive.mode == WallMode::servo) {
      const double target = drive.target_stress * box.area(wall.axis);
      const double max_speed = servo_speed_cap(box, wall, target, servo);
      const double error = target - wall.force;
      inward = wall.stiffness > 0.0 ? servo.gain * error / (wall.stiffness * dt)
                                    : (error > 0.0 ? max_speed : -max_speed);
      inward = std::clamp(inward, -max_speed, max_speed);
    }
    wall.velocity = wall.inward_sign() * inward;
    wall.position += wall.velocity * dt;
  }
}

} // namespace g0lab
