#include "g0lab/analysis/state_measures.hpp"

#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"

#include <algorithm>

namespace g0lab {

namespace {

CoordinationNumber coordination(const std::vector<int>& per_clump, int contacts) {
  CoordinationNumber cn;
  const int n = static_cast<int>(per_clump.size());
  cn.contacts = contacts;
  for (int k : per_clump) {
    cn.n0 += (k == 0);
    cn.n1 += (k == 1);
  }
  cn.raw = n > 0 ? 2.0 * contacts / n : 0.0;
  const int active = n - cn.n0 - cn.n1;
  cn.mechanical = active > 0 ? (2.0 * contacts - cn.n1) / active : 0.0;
  return cn;
}

} // namespace

std::vector<ContactRecord> touching_contacts(const Specimen& specimen, const NeighborList& list) {
  std::vector<ContactRecord> out;
  const auto& sph = specimen.spheres;
  const double e_star = specimen.material.effective_young();
  const double g_star = specimen.material.effective_shear();
  const int rows = static_cast<int>(list.row_start.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int e = list.row_start[i]; e < list.row_start[i + 1]; ++e) {
      const int j = list.partner[e];
      const Vec3 shift = specimen.cell ? specimen.cell->shift(list.image[e]) : Vec3::Zero().eval();
      const auto g = contact::sphere_pair_geometry(sph, i, j, shift);
      if (!g.touching())
        continue;
      const auto h = contact::hertz_normal(e_star, g.radius, g.overlap);
      out.push_back({i, j, sph.clump[i], sph.clump[j], -1, g.normal,
                     list.shear[e] - h.force * g.normal, g.arm1, g.arm2, h.force, h.stiffness,
                     contact::mindlin_stiffness(g_star, h.contact_radius), shift});
    }
  for (std::size_t e = 0; e < list.wall_sphere.size(); ++e) {
    const int i = list.wall_sphere[e], w = list.wall_index[e];
    const auto g = contact::sphere_wall_geometry(sph, i, specimen.box.walls[w]);
    if (!g.touching())
      continue;
    const auto h = contact::hertz_normal(e_star, g.radius, g.overlap);
    out.push_back({i, -1, sph.clump[i], -1, w, g.normal, list.wall_shear[e] - h.force * g.normal,
                   g.arm1, g.arm2, h.force, h.stiffness,
                   contact::mindlin_stiffness(g_star, h.contact_radius)});
  }
  return out;
}

double deviatoric_intensity(const Mat3& fabric) {
  const double tr = fabric.trace();
  if (tr <= 0.0)
    return 0.0;
  const Mat3 dev = fabric / tr - Mat3::Identity() / 3.0;
  return std::sqrt(1.5 * dev.cwiseProduct(dev).sum());
}

StateMeasures measure_state(const Specimen& specimen, const NeighborList& list) {
  StateMeasures m;
  m.periodic = specimen.cell.has_value();
  const auto& box = specimen.box;
  const double volume = specimen.volume();
  m.solid_fraction = specimen.solid_volume() / volume;
  m.void_ratio = 1.0 / m.solid_fraction - 1.0;

  const int n = static_cast<int>(specimen.clumps.size());
  std::vector<int> sphere_count(n, 0), particle_count(n, 0);
  std::vector<std::pair<int, int>> clump_pairs;
  int sphere_contacts = 0, normals = 0;
  for (const auto& c : touching_contacts(specimen, list)) {
    // Love-Weber: sum over clumps of (contact point - centroid) x force, per contact the
    // branch (arm1 - arm2) times the force on body 1; compression positive.
    m.love_weber -= (c.arm1 - c.arm2) * c.force.transpose() / volume;
    if (c.wall >= 0) {
      ++m.wall_contacts;
      continue;
    }
    ++sphere_contacts;
    ++sphere_count[c.clump1];
    ++sphere_count[c.clump2];
    clump_pairs.emplace_back(std::min(c.clump1, c.clump2), std::max(c.clump1, c.clump2));
    m.contact_normal_fabric += c.normal * c.normal.transpose();
    ++normals;
  }
  std::sort(clump_pairs.begin(), clump_pairs.end());
  clump_pairs.erase(std::unique(clump_pairs.begin(), clump_pairs.end()), clump_pairs.end());
  for (const auto& [a, b] : clump_pairs) {
    ++particle_count[a];
    ++particle_count[b];
  }
  for (int a = 0; a < 3; ++a)
    m.wall_stress[a] = specimen.cell ? m.love_weber(a, a) : box.stress(a);
  m.mean_stress = (m.wall_stress[0] + m.wall_stress[1] + m.wall_stress[2]) / 3.0;
  m.deviatoric_stress = m.wall_stress[2] - 0.5 * (m.wall_stress[0] + m.wall_stress[1]);
  m.cn_sphere = coordination(sphere_count, sphere_contacts);
  m.cn_particle = coordination(particle_count, static_cast<int>(clump_pairs.size()));
  if (normals > 0)
    m.contact_normal_fabric /= normals;
  for (const Quat& q : specimen.clumps.orientation) {
    const Vec3 axis = q * Vec3::UnitX();
    m.orientation_fabric += axis * axis.transpose();
  }
  if (n > 0)
    m.orientation_fabric /= n;
  return m;
}

} // namespace g0lab

namespace g0lab {

NeighborList stored_contacts(const Specimen& specimen, double skin) {
  NeighborList list(skin);
  list.seed_history(specimen.pair_history, specimen.wall_history);
  list.build(specimen);
  return list;
}

StateMeasures measure_specimen(const Specimen& specimen, double skin) {
  return measure_state(specimen, stored_contacts(specimen, skin));
}

} // namespace g0lab
