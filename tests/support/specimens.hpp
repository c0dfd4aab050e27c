// Small generated specimens shared by the tests.
#pragma once

#include "g0lab/protocol/generation.hpp"
#include "g0lab/protocol/preparation.hpp"
#include "g0lab/protocol/probe.hpp"

namespace g0lab::test {

// `particles` clumps of the protocol shape `aspect_ratio` placed at random in a cube of six walls.
// `periodic`: in a cubic periodic cell instead.
inline Specimen generated_specimen(int particles, double aspect_ratio, std::uint64_t seed,
                                   std::optional<double> deposition_angle = std::nullopt,
                                   bool periodic = false) {
  Specimen s;
  s.templates.push_back(shape::protocol_template(aspect_ratio));
  GenerationSettings g;
  g.particles = particles;
  g.seed = seed;
  g.deposition_angle = deposition_angle;
  g.periodic = periodic;
  generate_specimen(s, g);
  return s;
}

// The same, pulled 15 % towards the centre of the box: most subspheres overlap a neighbour (a
// dense contact network for the force kernel, gravity on, friction 0.5).
inline Specimen pressed_specimen(int particles, double aspect_ratio, std::uint64_t seed) {
  Specimen s = generated_specimen(particles, aspect_ratio, seed);
  const Vec3 centre = 0.5 * Vec3::Constant(s.box.length(0));
  for (auto& x : s.clumps.position)
    x = centre + 0.85 * (x - centre);
  s.update_sphere_positions();
  s.material.friction = 0.5;
  s.gravity = Vec3(0.0, 0.0, -9.81);
  return s;
}

// A specimen taken through the protocol's preparation, with what a probe of it must reuse.
struct PreparedSpecimen {
  Specimen specimen;
  PreparationSettings prep;
  double time_step = 0.0;
};

inline PreparedSpecimen prepared(Specimen specimen, const PreparationSettings& prep) {
  PreparedSpecimen p{std::move(specimen), prep, 0.0};
  p.time_step = prepare_specimen(p.specimen, p.prep, nullptr).time_step;
  return p;
}

// Probe settings at the preparation's pressure, time step, skin and servo.
inline ProbeSettings probe_settings(const PreparedSpecimen& p) {
  ProbeSettings settings;
  settings.confining_pressure = p.prep.confining_pressure;
  settings.time_step = p.time_step;
  settings.skin = p.prep.skin;
  settings.servo = p.prep.servo;
  return settings;
}

} // namespace g0lab::test
