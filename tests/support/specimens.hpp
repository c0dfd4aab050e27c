// Small generated specimens shared by the tests.
#pragma once

#include "g0lab/protocol/generation.hpp"

namespace g0lab::test {

// `particles` clumps of the protocol shape `aspect_ratio` placed at random in a cube of six walls.
inline Specimen generated_specimen(int particles, double aspect_ratio, std::uint64_t seed,
                                   std::optional<double> deposition_angle = std::nullopt) {
  Specimen s;
  s.templates.push_back(shape::protocol_template(aspect_ratio));
  GenerationSettings g;
  g.particles = particles;
  g.seed = seed;
  g.deposition_angle = deposition_angle;
  generate_specimen(s, g);
  return s;
}

} // namespace g0lab::test
