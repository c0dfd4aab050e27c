#include "g0lab/analysis/microstructure.hpp"

namespace g0lab {

Microstructure measure_microstructure(const Specimen& specimen, double skin) {
  // One contact list for both measures.
  const NeighborList list = stored_contacts(specimen, skin);
  Microstructure m;
  m.state = measure_state(specimen, list);
  m.orientation = orientation_histogram(specimen);
  if (specimen.material.friction > 0.0)
    m.friction = mobilised_friction(touching_contacts(specimen, list), specimen.material.friction);
  return m;
}

} // namespace g0lab
