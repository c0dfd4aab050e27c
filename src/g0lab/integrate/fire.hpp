// FIRE, the fast inertial relaxation engine (Bitzek et al., PRL 97, 170201, 2006), in the form of
// "FIRE 2.0" (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020, algorithm 2: semi-implicit
// Euler, an initial delay, half a step back on a restart). It relaxes a frictionless packing of
// clumps with rotation locked under servo walls to a minimum of its enthalpy: the clumps'
// translations and the inward coordinates of the six walls are the degrees of freedom, a wall
// pushed by its target force minus its measured force. Damped servo dynamics reach such a
// minimum too, but the servo hunts around p0 for most of the stage (±1.5 % for 90,000 steps at
// 1000 clumps) while the walls here move as inertial bodies inside the same descent.
// Only for a specimen whose contacts carry no history and no torque (relaxes_by_fire): there the
// static state is a minimum of elastic energy plus the walls' work, the step length does not
// enter the forces, and the path may be chosen freely.
#pragma once

#include "g0lab/boundary/wall_drive.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/state/specimen.hpp"

#include <cstdint>

namespace g0lab {

struct FireSettings {
  // dt_max over the preparation's time step (0.5 of the Rayleigh step): 1.0 Rayleigh step. With
  // 1.4 (0.7 x 2) a 1000-clump stage still hovered at ratio 2-4e-3 after 120,000 steps.
  double max_timestep_factor = 2.0;
  double min_timestep_factor = 0.02;
  double timestep_increase = 1.1;
  double timestep_decrease = 0.5;
  double alpha_start = 0.25;
  double alpha_decrease = 0.99;
  int delay_steps = 20; // steps of positive power before dt grows; no dt cut in the first ones
  // A wall's mass is this times its contact stiffness times dt_max^2: its oscillation against
  // the clumps it touches then takes 2 pi / sqrt(factor) steps of dt_max (stable above 1/4).
  double wall_mass_factor = 1.0;
};

// What a checkpoint keeps to resume a relaxation bit for bit.
struct FireState {
  double time_step = 0.0; // 0: not started (the relaxer starts at its base step)
  double alpha = 0.0;
  std::int64_t steps = 0;
  std::int64_t positive_steps = 0; // since the last restart
  std::int64_t restarts = 0;
};

// True where FIRE may relax the specimen: no friction (no tangential history) and rotation
// locked (frictionless clumps turn under normal forces; in the rotation-free stage FIRE was
// measured slower than the damped servo and to give denser packings, docs/modelling.md).
bool relaxes_by_fire(const Specimen& specimen);

class FireRelaxer {
public:
  FireRelaxer(const FireSettings& settings, double base_time_step, const FireState& resume = {});

  // One step from the forces and wall forces of the last evaluation; every drive must be a
  // servo (its target stress is the wall's load) and the specimen must satisfy relaxes_by_fire.
  // Moves clumps and walls and places the subspheres; returns the step length it moved them by.
  double advance(Specimen& specimen, const WallDrives& drives, const ServoSettings& servo,
                 const TeamShares& shares);

  const FireState& state() const { return state_; }
  // The step length of the last move (the base step before the first).
  double time_step() const { return state_.time_step; }

private:
  // Sets the step and the mixing for this step from the power; true on a restart.
  bool adapt(double power);

  FireSettings settings_;
  double base_time_step_;
  FireState state_;
};

} // namespace g0lab
