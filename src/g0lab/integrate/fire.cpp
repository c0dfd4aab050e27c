#include "g0lab/integrate/fire.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace g0lab {

bool relaxes_by_fire(const Specimen& specimen) {
  return specimen.rotation_locked && specimen.material.friction == 0.0 &&
         specimen.material.wall_friction == 0.0;
}

FireRelaxer::FireRelaxer(const FireSettings& settings, double base_time_step,
                         const FireState& resume)
    : settings_(settings), base_time_step_(base_time_step), state_(resume) {
  if (state_.time_step == 0.0) {
    state_.time_step = base_time_step;
    state_.alpha = settings.alpha_start;
  }
}

bool FireRelaxer::adapt(double power) {
  const auto& s = settings_;
  const bool restart = !(power > 0.0);
  if (!restart) {
    if (++state_.positive_steps > s.delay_steps) {
      state_.time_step =
          std::min(state_.time_step * s.timestep_increase, s.max_timestep_factor * base_time_step_);
      state_.alpha *= s.alpha_decrease;
    }
  } else {
    state_.positive_steps = 0;
    ++state_.restarts;
    if (state_.steps >= s.delay_steps) {
      if (state_.time_step * s.timestep_decrease >= s.min_timestep_factor * base_time_step_)
        state_.time_step *= s.timestep_decrease;
      state_.alpha = s.alpha_start;
    }
  }
  ++state_.steps;
  return restart;
}

double FireRelaxer::advance(Specimen& specimen, const WallDrives& drives,
                            const ServoSettings& servo, const TeamShares& shares) {
  if (!relaxes_by_fire(specimen))
    throw std::logic_error("FIRE relaxation of a specimen with friction or free rotation");
  auto& c = specimen.clumps;
  WallBox& box = specimen.box;
  const int n = static_cast<int>(c.size());
  const double dt_max = settings_.max_timestep_factor * base_time_step_;

  // The power of the forces on every degree of freedom: clumps and walls (inward).
  struct WallLoad {
    double push, cap, mass;
  };
  std::array<WallLoad, 6> walls;
  double power = blocked_sums<1>(
      n, [&](int k) { return std::array<double, 1>{c.force[k].dot(c.velocity[k])}; })[0];
  for (int w = 0; w < 6; ++w) {
    const Wall& wall = box.walls[w];
    if (drives[w].mode != WallMode::servo)
      throw std::logic_error("FIRE relaxation needs every wall on a servo");
    const double target = drives[w].target_stress * box.area(wall.axis);
    walls[w] = {target - wall.force, servo_speed_cap(box, wall, target, servo),
                settings_.wall_mass_factor * wall.stiffness * dt_max * dt_max};
    power += walls[w].push * wall.inward_sign() * wall.velocity;
  }
  const bool restart = adapt(power);
  const double dt = state_.time_step;

  // Kick (after a restart: half a step back, from rest), and the mass-weighted norms of the
  // clumps' velocities and forces that the mixing needs.
  const auto [speed2, force2] = blocked_sums<2>(n, [&](int k) {
    if (restart) {
      c.position[k] -= (0.5 * dt) * c.velocity[k];
      c.velocity[k].setZero();
    }
    c.velocity[k] += (dt * c.inverse_mass[k]) * c.force[k];
    return std::array<double, 2>{c.mass[k] * c.velocity[k].squaredNorm(),
                                 c.inverse_mass[k] * c.force[k].squaredNorm()};
  });
  // v <- (1 - alpha) v + alpha |v| F / |F| in mass-weighted coordinates.
  const double alpha = state_.alpha;
  const double steer = force2 > 0.0 ? alpha * std::sqrt(speed2 / force2) : 0.0;
#pragma omp parallel
  {
    const auto [first, last] = shares.mine(n);
    for (int k = first; k < last; ++k) {
      c.velocity[k] = (1.0 - alpha) * c.velocity[k] + (steer * c.inverse_mass[k]) * c.force[k];
      c.position[k] += dt * c.velocity[k];
      specimen.place_spheres(k);
    }
  }

  // Walls: inertial under their load, at most at the servo's speed (a wall without contacts has
  // no mass and closes at the approach cap, as a servo wall does).
  for (int w = 0; w < 6; ++w) {
    Wall& wall = box.walls[w];
    const WallLoad& load = walls[w];
    double inward = wall.inward_sign() * wall.velocity;
    if (restart) {
      wall.position -= 0.5 * dt * wall.velocity;
      inward = 0.0;
    }
    inward =
        load.mass > 0.0 ? inward + dt * load.push / load.mass : std::copysign(load.cap, load.push);
    inward = std::clamp(inward, -load.cap, load.cap);
    wall.velocity = wall.inward_sign() * inward;
    wall.position += wall.velocity * dt;
  }
  return dt;
}

} // namespace g0lab
