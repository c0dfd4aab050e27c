// How close the clump-clump contacts of a state sit to the Coulomb limit: the mobilised friction
// m = |Ft| / (mu Fn) of each contact. A contact at m = 1 slides under any further shear, so the
// share of contacts (and of the tangential stiffness) near m = 1 tells how much of a specimen's
// small-strain response is set by sliding rather than by the elastic contact network (issue of
// the loose specimens, docs/modelling.md).
#pragma once

#include "g0lab/analysis/state_measures.hpp"

#include <array>
#include <vector>

namespace g0lab {

struct MobilisedFriction {
  // m >= 1 - tolerance counts as near the limit: within 0.1 %, 1 % and 5 % of it.
  static constexpr std::array<double, 3> tolerances{1e-3, 1e-2, 5e-2};
  static constexpr int bins = 20; // of width 0.05 over [0, 1]; m = 1 falls in the last one

  int contacts = 0;  // clump-clump contacts with Fn > 0 (walls are frictionless in the probe)
  double mean = 0.0; // of m over the contacts
  std::array<int, bins> histogram{};
  std::array<double, 3> fraction_near_limit{}; // of the contacts
  // Of the tangential stiffness: sum of kt over the contacts near the limit / sum over all. The
  // stiffness a sliding contact loses is its kt, so this is the share of the shear stiffness the
  // Coulomb limit can take away.
  std::array<double, 3> stiffness_fraction_near_limit{};
};

// Over the clump-clump contacts of `contacts` (wall contacts are skipped) with friction mu > 0.
MobilisedFriction mobilised_friction(const std::vector<ContactRecord>& contacts, double mu);

// Of a specimen as stored (its saved contact history), with the friction it holds.
MobilisedFriction measure_mobilised_friction(const Specimen& specimen, double skin);

} // namespace g0lab
