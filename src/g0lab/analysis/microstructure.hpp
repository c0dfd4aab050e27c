// The microstructure of one state, as analysis.json and probe.json record it: stresses, void
// ratio, coordination numbers and fabric, the long-axis histograms, and the mobilised friction of
// the contacts.
#pragma once

#include "g0lab/analysis/mobilised_friction.hpp"
#include "g0lab/analysis/orientation.hpp"
#include "g0lab/analysis/state_measures.hpp"

#include <optional>

namespace g0lab {

struct Microstructure {
  StateMeasures state;
  OrientationHistogram orientation;
  std::optional<MobilisedFriction> friction; // none for a frictionless state
};

// From one contact list of the stored state (neighbour list of the given skin).
Microstructure measure_microstructure(const Specimen& specimen, double skin);

} // namespace g0lab
