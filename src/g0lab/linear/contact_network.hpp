// The contact network of a specimen for the linear solve: the touching contacts with their kn,
// kt, forces and lever arms, the per-contact stiffness blocks (sticking, sliding, geometric), the
// slip set, and the DOF numbering after rattlers are peeled.
#pragma once

#include "g0lab/linear/solver_common.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

Mat3 cross_matrix(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

std::string wall_name(int w) {
  return fmt::format("{}{}", axis_name(w / 2), w % 2 ? '+' : '-');
}

// One touching contact, with everything the assembly needs.
struct Contact {
  int clump1 = -1, clump2 = -1; // clump2 = -1 for a wall contact
  int wall = -1;
  Vec3 normal;                    // from body 1 to body 2 (into the wall)
  double kn = 0, kt = 0, fn = 0;  // kt = 0: frictionless
  Vec3 shear = Vec3::Zero();      // tangential force on body 1, in the tangent plane
  Vec3 arm1, arm2;                // contact point minus the centroids
  Vec3 centre1, centre2;          // subsphere centres minus the centroids
  double reach1 = 0, reach2 = 0;  // subsphere centre to contact point, r - overlap / 2
  double distance = 0;            // between the subsphere centres
  double overlap = 0, radius = 0; // Hertz overlap and effective radius R*
  bool at_limit = false;
};

std::vector<Contact> gather_contacts(const Specimen& s, double skin) {
  NeighborList list(skin);
  list.seed_history(s.pair_history, s.wall_history);
  list.build(s);
  const double e_star = s.material.effective_young(), g_star = s.material.effective_shear();
  const double mu = s.material.friction;
  const auto& sph = s.spheres;
  std::vector<Contact> out;
  for (const ContactRecord& r : touching_contacts(s, list)) {
    const bool wall = r.wall >= 0;
    const auto g = wall ? contact::sphere_wall_geometry(sph, r.sphere1, s.box.walls[r.wall])
                        : contact::sphere_pair_geometry(sph, r.sphere1, r.sphere2, r.shift);
    const auto normal = contact::hertz_normal(e_star, g.radius, g.overlap);
    Contact c;
    c.clump1 = r.clump1;
    c.clump2 = r.clump2;
    c.wall = r.wall;
    c.normal = g.normal;
    c.kn = normal.stiffness;
    c.fn = normal.force;
    c.overlap = g.overlap;
    c.radius = g.radius;
    c.arm1 = g.arm1;
    c.arm2 = g.arm2;
    c.centre1 = sph.arm[r.sphere1];
    c.reach1 = sph.radius[r.sphere1] - 0.5 * g.overlap;
    if (!wall && mu > 0.0) {
      c.kt = contact::mindlin_stiffness(g_star, normal.contact_radius);
      // The stored shear is from the last force evaluation: carry it into the current plane.
      c.shear = contact::carry_shear(r.force + c.fn * g.normal, g.normal, 0.0);
      c.at_limit = c.shear.norm() >= mu * c.fn * (1.0 - limit_tolerance);
    }
    if (!wall) {
      c.centre2 = sph.arm[r.sphere2];
      c.reach2 = sph.radius[r.sphere2] - 0.5 * g.overlap;
      c.distance = sph.radius[r.sphere1] + sph.radius[r.sphere2] - g.overlap;
    }
    out.push_back(c);
  }
  return out;
}

// Contact-point displacement of a clump on its scaled DOFs (u, l theta): u + theta x arm.
Mat36 point_map(const Vec3& arm, double length) {
  Mat36 b;
  b << Mat3::Identity(), -cross_matrix(arm) / length;
  return b;
}

// The affine part of a pair's relative contact displacement in a periodic cell (body 1 minus body
// 2, as pair_map) for the strain in Voigt order (e_xx, e_yy, e_zz, g_yz, g_xz, g_xy; engineering
// shears): the cell's strain moves the centroid of clump 2's image by E l relative to clump 1's,
// l = arm1 - arm2 the branch between them, so the pair's d changes by -E l.
Mat36 strain_map(const Contact& c) {
  const Vec3 l = c.arm1 - c.arm2;
  Mat36 m;
  m << l[0], 0, 0, 0, 0.5 * l[2], 0.5 * l[1], //
      0, l[1], 0, 0.5 * l[2], 0, 0.5 * l[0],  //
      0, 0, l[2], 0.5 * l[1], 0.5 * l[0], 0;
  return -m;
}

// The contact law's 3x3 tangent on the relative contact displacement d (force on body 1 is
// -K d) while the contact sticks.
Mat3 sticking_law(const Contact& c) {
  const Mat3 nn = c.normal * c.normal.transpose();
  return c.kn * nn + c.kt * (Mat3::Identity() - nn);
}

// What sliding changes in it, split into a symmetric part (factorised with the sticking law) and
// the coupling: at the limit the shear follows mu dFn along the slip direction t, and only the
// stiffness across t stays. A contact that slides for the fraction `slide` of a load step has the
// average of the sticking and the sliding law over the step.
void sliding_change(const Contact& c, double slide, const Vec3& t, double mu, Mat3& sym,
                    Mat3& nonsym) {
  sym = -slide * c.kt * t * t.transpose();
  nonsym = -slide * mu * c.kn * t * c.normal.transpose();
}

// The geometric response of a pair's generalised forces (rows u1, theta1, u2, theta2, unscaled;
// the force kernel linearised at constant contact law, stiffness-signed) to motions given per
// column by the increment of subsphere centre 2 minus centre 1 (`centres`, which turns the normal:
// Fn and the shear turn with it, and the lever arms move), the bodies' mean spin about the normal
// (`twist`, which turns the shear) and the turning of each body's own subsphere centre (`turn1`,
// `turn2`, which moves its lever arm).
template <int cols>
Eigen::Matrix<double, 12, cols> geometric_response(const Contact& c,
                                                   const Eigen::Matrix<double, 3, cols>& centres,
                                                   const Eigen::Matrix<double, 1, cols>& twist,
                                                   const Eigen::Matrix<double, 3, cols>& turn1,
                                                   const Eigen::Matrix<double, 3, cols>& turn2) {
  using Block = Eigen::Matrix<double, 3, cols>;
  const Vec3& n = c.normal;
  const Block dn = (Mat3::Identity() - n * n.transpose()) * centres / c.distance;
  const Block dforce = -c.fn * dn - n * (c.shear.transpose() * dn) + n.cross(c.shear) * twist;
  // arm = centre + reach n with reach = r - overlap / 2 and d(overlap) = -n . centres
  const Block darm1 = 0.5 * n * n.transpose() * centres + c.reach1 * dn + turn1;
  const Block darm2 = -0.5 * n * n.transpose() * centres - c.reach2 * dn + turn2;
  const Vec3 f1 = c.shear - c.fn * n;
  Eigen::Matrix<double, 12, cols> dgen;
  dgen.template middleRows<3>(0) = dforce;
  dgen.template middleRows<3>(3) = -cross_matrix(f1) * darm1 + cross_matrix(c.arm1) * dforce;
  dgen.template middleRows<3>(6) = -dforce;
  dgen.template middleRows<3>(9) = cross_matrix(f1) * darm2 - cross_matrix(c.arm2) * dforce;
  return -dgen;
}

// Geometric stiffness of a pair contact on the unscaled (u1, theta1, u2, theta2): the rotations
// turn the shear about the normal and the subsphere centres about the centroids.
Mat12 pair_geometric(const Contact& c) {
  const Vec3& n = c.normal;
  Mat3x12 centres; // increment of subsphere centre 2 minus centre 1
  centres << -Mat3::Identity(), cross_matrix(c.centre1), Mat3::Identity(), -cross_matrix(c.centre2);
  Row12 twist = Row12::Zero();
  twist.segment<3>(3) = 0.5 * n.transpose();
  twist.segment<3>(9) = 0.5 * n.transpose();
  Mat3x12 turn1 = Mat3x12::Zero(), turn2 = Mat3x12::Zero();
  turn1.block<3, 3>(0, 3) = -cross_matrix(c.centre1);
  turn2.block<3, 3>(0, 9) = -cross_matrix(c.centre2);
  return geometric_response<12>(c, centres, twist, turn1, turn2);
}

// In a periodic cell, the geometric response of a pair to the cell's strain (Voigt columns): the
// strain moves the centre of subsphere 2's image relative to subsphere 1's by E l (l = arm1 - arm2,
// the branch between the centroids; the bodies do not turn). Rows as pair_geometric's.
Eigen::Matrix<double, 12, 6> pair_geometric_strain(const Contact& c) {
  return geometric_response<6>(c, Mat36(-strain_map(c)), Eigen::Matrix<double, 1, 6>::Zero(),
                               Mat36::Zero(), Mat36::Zero());
}

// The strain's generalised force of a pair, M(l)^T F1 (the virial of the force on body 1 along
// the branch, Voigt; strain_map is -M), is the cell's volume times its stress (tension positive)
// summed over the pairs. Its geometric increment: M^T of the force's geometric increment, and
// M(dl)^T F1 with dl = du2 - du1 + E l, the branch's own increment (translations only).
// Returned: the rows on (u1, theta1, u2, theta2) (unscaled) and on the strain.
struct StrainRows {
  Eigen::Matrix<double, 6, 12> particles;
  Mat6 strain;
};
StrainRows pair_geometric_strain_rows(const Contact& c, const Mat12& geometric,
                                      const Eigen::Matrix<double, 12, 6>& geometric_strain) {
  const Mat36 m = -strain_map(c);
  const Vec3 f1 = c.shear - c.fn * c.normal;
  StrainRows r;
  // The force's increment is minus the top rows of the (stiffness-signed) geometric blocks.
  r.particles = -m.transpose() * geometric.topRows<3>();
  r.strain = -m.transpose() * geometric_strain.topRows<3>();
  // M(v)^T F1 = sum_j F1 . (E_j v): per strain j the row F1^T E_j.
  Mat36 virial_rows; // row-wise: column j is E_j^T F1
  for (int j = 0; j < 6; ++j) {
    Vec6 unit = Vec6::Unit(j);
    Mat3 e;
    e << unit[0], 0.5 * unit[5], 0.5 * unit[4], //
        0.5 * unit[5], unit[1], 0.5 * unit[3],  //
        0.5 * unit[4], 0.5 * unit[3], unit[2];
    virial_rows.col(j) = e.transpose() * f1;
  }
  r.particles.middleCols<3>(0) -= virial_rows.transpose(); // dl = -du1 ...
  r.particles.middleCols<3>(6) += virial_rows.transpose(); // ... + du2
  r.strain += virial_rows.transpose() * m;                 // ... + E l
  return r;
}

struct PairBlocks {
  Mat12 sym, nonsym;
};
struct WallBlocks {
  Mat7 sym, nonsym; // DOFs: the clump's six, then the wall's
};

// The relative contact displacement of a pair on the scaled DOFs (u1, l1 theta1, u2, l2 theta2):
// the lengths l1, l2 scale the rotations so that all entries of the blocks are in N/m.
Mat3x12 pair_map(const Contact& c, double l1, double l2) {
  Mat3x12 b;
  b << point_map(c.arm1, l1), -point_map(c.arm2, l2);
  return b;
}

Mat12 pair_sticking(const Contact& c, double l1, double l2) {
  const Mat3x12 b = pair_map(c, l1, l2);
  return b.transpose() * sticking_law(c) * b;
}

PairBlocks pair_sliding(const Contact& c, double l1, double l2, double slide, const Vec3& t,
                        double mu) {
  Mat3 sym, nonsym;
  sliding_change(c, slide, t, mu, sym, nonsym);
  const Mat3x12 b = pair_map(c, l1, l2);
  return {b.transpose() * sym * b, b.transpose() * nonsym * b};
}

// The geometric stiffness of a pair on the scaled DOFs.
Mat12 pair_prestress(const Contact& c, double l1, double l2) {
  Eigen::Matrix<double, 12, 1> s = Eigen::Matrix<double, 12, 1>::Ones();
  s.segment<3>(3).setConstant(1.0 / l1);
  s.segment<3>(9).setConstant(1.0 / l2);
  return s.asDiagonal() * pair_geometric(c) * s.asDiagonal();
}

WallBlocks wall_blocks(const Contact& c, double l1, bool prestress) {
  Eigen::Matrix<double, 3, 7> b;
  b << point_map(c.arm1, l1), -Vec3::Unit(c.wall / 2);
  WallBlocks out{b.transpose() * (c.kn * c.normal * c.normal.transpose()) * b, Mat7::Zero()};
  // The wall normal is fixed, so only the lever arm of -Fn n about the centroid turns.
  if (prestress)
    out.nonsym.block<3, 3>(3, 3) =
        cross_matrix(c.fn * c.normal) * cross_matrix(c.centre1) / (l1 * l1);
  return out;
}

// The contacts that slide in a load step: for each, the fraction of the step it slides for (1 for
// a contact at the limit that the step loads further, less for one that reaches the limit within
// the step) and the slip direction (unit, in the tangent plane).
struct SlipSet {
  std::vector<int> contacts; // ascending
  std::vector<double> fraction;
  std::vector<Vec3> direction;
  // Per contact: how the step's contact law moves with the contact displacement d through the
  // fraction and the direction (the force on body 1 is -(K + change) d to first order in a change
  // of d); zero for a contact that slides for the whole step. Not part of the set's identity.
  std::vector<Mat3> change;

  std::size_t size() const { return contacts.size(); }
  void add(int k, double f, const Vec3& t, const Mat3& law_change = Mat3::Zero()) {
    contacts.push_back(k);
    fraction.push_back(f);
    direction.push_back(t);
    change.push_back(law_change);
  }
  bool operator==(const SlipSet& o) const {
    return contacts == o.contacts && fraction == o.fraction && direction == o.direction;
  }
};

// The load-bearing network: the contacts among the clumps left after removing rattlers, their
// DOF numbering and the block sparsity pattern of the particle matrix (both triangles stored).
// Its six boundary DOFs are the walls' displacements, or in a periodic cell the cell's strain
// (Voigt order, strain_map), which every pair contact feels.
struct Network {
  bool periodic = false;
  std::vector<Contact> contacts;
  std::vector<int> kept;              // per specimen clump: network index, -1 for a rattler
  std::vector<double> length;         // rotation scale per network clump: its bounding radius
  std::vector<int> at_limit;          // contacts at the Coulomb limit
  std::array<double, 6> wall_force{}; // Fn summed over every touching wall contact, N
  int rattlers = 0;
  int pair_contacts = 0;
  Sparse pattern;
  std::vector<std::array<int, 6>> block_start; // value index of a block's top entry per column
  std::vector<std::array<int, 4>> blocks;      // per contact: blocks 11, 12, 21, 22 (walls: 11)

  int clumps() const { return static_cast<int>(length.size()); }
  int dofs() const { return 6 * clumps(); }
};

// Peels clumps with fewer than two contacts until none is left: such a clump moves with its one
// neighbour and adds nothing, so removing it is exact. The rest go to net (kept, length, contacts).
void peel_rattlers(const Specimen& s, const std::vector<Contact>& all, Network& net) {
  const int n = static_cast<int>(s.clumps.size());
  std::vector<std::vector<int>> touching(n);
  for (int k = 0; k < static_cast<int>(all.size()); ++k) {
    touching[all[k].clump1].push_back(k);
    if (all[k].clump2 >= 0)
      touching[all[k].clump2].push_back(k);
  }
  std::vector<int> degree(n), queue;
  std::vector<char> removed(n, 0), contact_gone(all.size(), 0);
  for (int c = 0; c < n; ++c) {
    degree[c] = static_cast<int>(touching[c].size());
    if (degree[c] < 2)
      queue.push_back(c);
  }
  while (!queue.empty()) {
    const int c = queue.back();
    queue.pop_back();
    if (removed[c])
      continue;
    removed[c] = 1;
    ++net.rattlers;
    for (int k : touching[c]) {
      if (contact_gone[k])
        continue;
      contact_gone[k] = 1;
      const int other = all[k].clump1 == c ? all[k].clump2 : all[k].clump1;
      if (other >= 0 && !removed[other] && --degree[other] < 2)
        queue.push_back(other);
    }
  }
  net.kept.assign(n, -1);
  for (int c = 0; c < n; ++c)
    if (!removed[c]) {
      net.kept[c] = net.clumps();
      net.length.push_back(s.templates[s.clumps.template_id[c]].bounding_radius);
    }
  for (std::size_t k = 0; k < all.size(); ++k)
    if (!contact_gone[k])
      net.contacts.push_back(all[k]);
}

// The sparsity pattern of the kept clumps' 6x6 blocks and where each contact's blocks start in
// it: the diagonal block of clump k has id k, then each ordered pair of distinct clumps.
void number_blocks(Network& net) {
  std::vector<std::pair<int, int>> pairs;
  for (const Contact& c : net.contacts) {
    if (c.wall >= 0)
      continue;
    ++net.pair_contacts;
    const int a = net.kept[c.clump1], b = net.kept[c.clump2];
    pairs.emplace_back(a, b);
    pairs.emplace_back(b, a);
    if (c.at_limit)
      net.at_limit.push_back(static_cast<int>(&c - net.contacts.data()));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  const auto block_id = [&](int a, int b) {
    if (a == b)
      return a;
    const auto it = std::lower_bound(pairs.begin(), pairs.end(), std::make_pair(a, b));
    return net.clumps() + static_cast<int>(it - pairs.begin());
  };
  std::vector<std::pair<int, int>> origin(net.clumps());
  for (int k = 0; k < net.clumps(); ++k)
    origin[k] = {k, k};
  origin.insert(origin.end(), pairs.begin(), pairs.end());

  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(origin.size() * 36);
  for (const auto& [row, col] : origin)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i)
        entries.emplace_back(6 * row + i, 6 * col + j, 0.0);
  net.pattern.resize(net.dofs(), net.dofs());
  net.pattern.setFromTriplets(entries.begin(), entries.end());
  net.pattern.makeCompressed();
  const int* outer = net.pattern.outerIndexPtr();
  const int* inner = net.pattern.innerIndexPtr();
  net.block_start.resize(origin.size());
  for (std::size_t id = 0; id < origin.size(); ++id)
    for (int j = 0; j < 6; ++j) {
      const int col = 6 * origin[id].second + j;
      net.block_start[id][j] = static_cast<int>(
          std::lower_bound(inner + outer[col], inner + outer[col + 1], 6 * origin[id].first) -
          inner);
    }
  for (const Contact& c : net.contacts) {
    const int a = net.kept[c.clump1];
    if (c.wall >= 0) {
      net.blocks.push_back({a, -1, -1, -1});
      continue;
    }
    const int b = net.kept[c.clump2];
    net.blocks.push_back({a, block_id(a, b), block_id(b, a), b});
  }
}

Network build_network(const Specimen& s, double skin) {
  Network net;
  net.periodic = s.cell.has_value();
  const std::vector<Contact> all = gather_contacts(s, skin);
  for (const Contact& c : all)
    if (c.wall >= 0)
      net.wall_force[c.wall] += c.fn;
  peel_rattlers(s, all, net);
  if (net.clumps() == 0)
    throw RunError("stiffness: no load-bearing contact network (every clump is a rattler)");
  number_blocks(net);
  return net;
}

} // namespace
} // namespace g0lab::linear
