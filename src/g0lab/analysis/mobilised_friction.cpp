#include "g0lab/analysis/mobilised_friction.hpp"

#include "g0lab/core/error.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace g0lab {

MobilisedFriction mobilised_friction(const std::vector<ContactRecord>& contacts, double mu) {
  if (!(mu > 0.0))
    throw RunError(fmt::format("mobilised friction: the friction must be positive, got {}", mu));
  MobilisedFriction out;
  double stiffness = 0.0, sum = 0.0;
  std::array<double, 3> near_stiffness{};
  std::array<int, 3> near{};
  for (const ContactRecord& c : contacts) {
    if (c.wall >= 0 || !(c.normal_force > 0.0))
      continue;
    const Vec3 shear = c.force - c.force.dot(c.normal) * c.normal;
    const double m = shear.norm() / (mu * c.normal_force);
    ++out.contacts;
    sum += m;
    stiffness += c.tangential_stiffness;
    // The stepper caps |Ft| at mu Fn, so m exceeds 1 only by rounding.
    const int bin =
        std::min(static_cast<int>(m * MobilisedFriction::bins), MobilisedFriction::bins - 1);
    ++out.histogram[bin];
    for (std::size_t k = 0; k < near.size(); ++k)
      if (m >= 1.0 - MobilisedFriction::tolerances[k]) {
        ++near[k];
        near_stiffness[k] += c.tangential_stiffness;
      }
  }
  if (out.contacts == 0)
    return out;
  out.mean = sum / out.contacts;
  for (std::size_t k = 0; k < near.size(); ++k) {
    out.fraction_near_limit[k] = static_cast<double>(near[k]) / out.contacts;
    out.stiffness_fraction_near_limit[k] = near_stiffness[k] / stiffness;
  }
  return out;
}

MobilisedFriction measure_mobilised_friction(const Specimen& specimen, double skin) {
  return mobilised_friction(touching_contacts(specimen, stored_contacts(specimen, skin)),
                            specimen.material.friction);
}

} // namespace g0lab
