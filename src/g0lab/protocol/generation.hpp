// Step 1 of the protocol: clumps at random, non-overlapping positions in a wall-bounded cube or a
// cubic periodic cell.
#pragma once

#include "g0lab/state/specimen.hpp"

#include <cstdint>
#include <optional>

namespace g0lab {

struct GenerationSettings {
  int particles = 4000;
  std::optional<double> deposition_angle; // rad; long axes at (cos, 0, sin); none = random
  std::uint64_t seed = 1;
  double initial_solid_fraction = 0.25; // of the cube, sets its size
  int attempts_per_clump = 20000;       // random sequential addition gives up after this
  bool periodic = false;                // a periodic cell instead of six walls
  bool shear_stress_control = false;    // its shears servo-controlled to zero shear stress
};

// Fills `specimen` (whose material and templates[0] are set) with clumps of template 0 in a
// cube of six walls, or (settings.periodic) a cubic periodic cell whose faces the clumps cross,
// its walls inactive. Throws RunError naming the key to change when the clumps cannot be placed.
void generate_specimen(Specimen& specimen, const GenerationSettings& settings);

// Clumps placed at random, non-overlapping positions in the axis-aligned region [lower, upper]
// (used by the pour benchmarks, which have their own box).
void place_clumps(Specimen& specimen, const GenerationSettings& settings, const Vec3& lower,
                  const Vec3& upper);

} // namespace g0lab
