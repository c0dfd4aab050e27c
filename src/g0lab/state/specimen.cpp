#include "g0lab/state/specimen.hpp"

#include <utility>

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
  clumps.id.push_back(c);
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

namespace {

template <class T> void permute(std::vector<T>& values, const std::vector<int>& order) {
  std::vector<T> old = std::move(values);
  values.clear();
  values.reserve(old.size());
  for (int k : order)
    values.push_back(old[k]);
}

} // namespace

std::vector<int> Specimen::reorder_clumps(const std::vector<int>& order) {
  auto& c = clumps;
  auto& s = spheres;
  const int n = static_cast<int>(c.size());
  // The subspheres in the clumps' new order, each clump's in its own order.
  std::vector<int> sphere_order;
  sphere_order.reserve(s.size());
  std::vector<int> first_sphere{0};
  for (int k : order) {
    for (int i = c.first_sphere[k]; i < c.first_sphere[k + 1]; ++i)
      sphere_order.push_back(i);
    first_sphere.push_back(static_cast<int>(sphere_order.size()));
  }
  // Every array of ClumpArrays and SphereArrays is per clump or per subsphere.
  permute(c.position, order);
  permute(c.orientation, order);
  permute(c.velocity, order);
  permute(c.angular_velocity, order);
  permute(c.force, order);
  permute(c.torque, order);
  permute(c.mass, order);
  permute(c.inertia, order);
  permute(c.inverse_mass, order);
  permute(c.inverse_inertia, order);
  permute(c.template_id, order);
  permute(c.is_sphere, order);
  permute(c.line_axis, order);
  permute(c.id, order);
  c.first_sphere = std::move(first_sphere);
  permute(s.body_offset, sphere_order);
  permute(s.radius, sphere_order);
  permute(s.position, sphere_order);
  permute(s.arm, sphere_order);
  for (int k = 0; k < n; ++k)
    for (int i = c.first_sphere[k]; i < c.first_sphere[k + 1]; ++i)
      s.clump[i] = k;
  std::vector<int> new_sphere(sphere_order.size());
  for (std::size_t i = 0; i < sphere_order.size(); ++i)
    new_sphere[sphere_order[i]] = static_cast<int>(i);
  for (std::size_t k = 0; k < pair_history.pair.size(); ++k) {
    auto& [i, j] = pair_history.pair[k];
    i = new_sphere[i];
    j = new_sphere[j];
    if (i > j) {
      std::swap(i, j);
      pair_history.shear[k] = -pair_history.shear[k];
    }
  }
  for (auto& pair : wall_history.pair)
    pair[0] = new_sphere[pair[0]];
  return new_sphere;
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
