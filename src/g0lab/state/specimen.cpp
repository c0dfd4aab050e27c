#include "g0lab/state/specimen.hpp"

namespace g0lab {

WallBox WallBox::cube(const Vec3& lower, const Vec3& upper) {
  WallBox box;
  for (int axis = 0; axis < 3; ++axis) {
    box.lower(axis) = Wall{axis, -1, lower[axis]};
    box.upper(axis) = Wall{axis, +1, upper[axis]};
  }
  return box;
}

void Specimen::add_clump(int template_id, const Vec3& position, const Quat& orientation) {
  const auto& t = templates.at(template_id);
  if (clumps.first_sphere.empty())
    clumps.first_sphere.push_back(0);
  clumps.position.push_back(position);
  clumps.orientation.push_back(orientation.normalized());
  clumps.velocity.push_back(Vec3::Zero());
  clumps.angular_velocity.push_back(Vec3::Zero());
  clumps.force.push_back(Vec3::Zero());
  clumps.torque.push_back(Vec3::Zero());
  const double scaled_density = material.density * material.density_scaling;
  clumps.mass.push_back(t.mass(scaled_density));
  clumps.inertia.push_back(t.inertia(scaled_density));
  clumps.inverse_mass.push_back(1.0 / clumps.mass.back());
  clumps.inverse_inertia.push_back(clumps.inertia.back().cwiseInverse());
  clumps.template_id.push_back(template_id);
  clumps.is_sphere.push_back(t.sphere_radii.size() == 1 && t.sphere_centres[0].isZero(0.0));
  clumps.line_axis.push_back(static_cast<std::int8_t>(t.line_axis()));
  const int c = static_cast<int>(clumps.size()) - 1;
  const Mat3 rotation = orientation.normalized().toRotationMatrix();
  for (std::size_t k = 0; k < t.sphere_radii.size(); ++k) {
    spheres.clump.push_back(c);
    spheres.body_offset.push_back(t.sphere_centres[k]);
    spheres.radius.push_back(t.sphere_radii[k]);
    const Vec3 arm = rotation * t.sphere_centres[k];
    spheres.arm.push_back(arm);
    spheres.position.push_back(position + arm);
  }
  clumps.first_sphere.push_back(static_cast<int>(spheres.size()));
}

void Specimen::update_sphere_positions() {
  const int n = static_cast<int>(clumps.size());
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c)
    place_spheres(c);
}

void Specimen::update_mass_properties() {
  const double scaled_density = material.density * material.density_scaling;
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    const auto& t = templates[clumps.template_id[c]];
    clumps.mass[c] = t.mass(scaled_density);
    clumps.inertia[c] = t.inertia(scaled_density);
    clumps.inverse_mass[c] = 1.0 / clumps.mass[c];
    clumps.inverse_inertia[c] = clumps.inertia[c].cwiseInverse();
  }
}

double Specimen::solid_volume() const {
  double v = 0.0;
  for (int id : clumps.template_id)
    v += templates[id].volume;
  return v;
}

} // namespace g0lab
