#include "g0lab/linear/stiffness_solver.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/linear/gmres.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/protocol/probe.hpp"

#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <cholmod.h>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <tuple>

namespace g0lab::linear {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat3x12 = Eigen::Matrix<double, 3, 12>;
using Row12 = Eigen::Matrix<double, 1, 12>;
using Sparse = Eigen::SparseMatrix<double>;

// A pivot, or an eigenvalue of a clump's own block, below this fraction of its diagonal scale is a
// floppy mode: rounding leaves ~1e-14 there, the softest load-bearing modes stay above ~1e-6.
constexpr double floppy_tolerance = 1e-9;
// Relative diagonal shift of the pass that finds every floppy pivot after LL' stopped at one.
constexpr double floppy_shift = 1e-12;
// |Ft| >= mu Fn within this relative tolerance is at the Coulomb limit.
constexpr double limit_tolerance = 1e-9;
constexpr int max_slip_iterations = 30;
// The probe is followed when more than this fraction of the contacts reaches the Coulomb limit
// within it. Below it the path is not worth its cost (~1 s per increment at 4000 clumps): on the
// dense 4000-clump AR 1.5 specimen 2 of 22,000 contacts reached it and the path moved G0 by 0.04 %.
constexpr double path_threshold = 1e-3;
constexpr int max_floppy_rounds = 50;
// Relative residual of an LU solve above which the tangent counts as singular (a sound solve
// leaves ~1e-14).
constexpr double lu_residual_tolerance = 1e-8;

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
                        : contact::sphere_pair_geometry(sph, r.sphere1, r.sphere2);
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

// Geometric stiffness of a pair contact on the unscaled (u1, theta1, u2, theta2): the force
// kernel linearised at constant contact law, i.e. the rotation of the normal (Fn and the shear
// turn with it), the twist of the shear and the motion of the lever arms.
Mat12 pair_geometric(const Contact& c) {
  const Vec3& n = c.normal;
  Mat3x12 centres; // increment of subsphere centre 2 minus centre 1
  centres << -Mat3::Identity(), cross_matrix(c.centre1), Mat3::Identity(), -cross_matrix(c.centre2);
  const Mat3x12 dn = (Mat3::Identity() - n * n.transpose()) * centres / c.distance;
  Row12 twist = Row12::Zero();
  twist.segment<3>(3) = 0.5 * n.transpose();
  twist.segment<3>(9) = 0.5 * n.transpose();
  const Mat3x12 dforce = -c.fn * dn - n * (c.shear.transpose() * dn) + n.cross(c.shear) * twist;
  // arm = centre + reach n with reach = r - overlap / 2 and d(overlap) = -n . centres
  Mat3x12 darm1 = 0.5 * n * n.transpose() * centres + c.reach1 * dn;
  darm1.block<3, 3>(0, 3) -= cross_matrix(c.centre1);
  Mat3x12 darm2 = -0.5 * n * n.transpose() * centres - c.reach2 * dn;
  darm2.block<3, 3>(0, 9) -= cross_matrix(c.centre2);
  const Vec3 f1 = c.shear - c.fn * n;
  Mat12 dgen;
  dgen.middleRows<3>(0) = dforce;
  dgen.middleRows<3>(3) = -cross_matrix(f1) * darm1 + cross_matrix(c.arm1) * dforce;
  dgen.middleRows<3>(6) = -dforce;
  dgen.middleRows<3>(9) = cross_matrix(f1) * darm2 - cross_matrix(c.arm2) * dforce;
  return -dgen;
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
struct Network {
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

Network build_network(const Specimen& s, double skin) {
  Network net;
  std::vector<Contact> all = gather_contacts(s, skin);
  for (const Contact& c : all)
    if (c.wall >= 0)
      net.wall_force[c.wall] += c.fn;

  // Peel clumps with fewer than two contacts until none is left: such a clump moves with its one
  // neighbour and adds nothing, so removing it is exact.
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
  if (net.clumps() == 0)
    throw RunError("stiffness: no load-bearing contact network (every clump is a rattler)");

  // Blocks: the diagonal one of clump k has id k, then each ordered pair of distinct clumps.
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
  return net;
}

void add_block(Sparse& m, const std::array<int, 6>& start, const Mat6& block) {
  double* v = m.valuePtr();
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
      v[start[j] + i] += block(i, j);
}

Mat6 read_block(const Sparse& m, const std::array<int, 6>& start) {
  Mat6 block;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
      block(i, j) = m.valuePtr()[start[j] + i];
  return block;
}

// Adds a contact's particle blocks into m: its 12x12, or the clump's 6x6 of a 7x7 wall block.
template <class Blocks> void scatter(const Network& net, int k, const Blocks& blocks, Sparse& m) {
  const auto& id = net.blocks[k];
  if (net.contacts[k].wall >= 0) {
    add_block(m, net.block_start[id[0]], blocks.template topLeftCorner<6, 6>());
    return;
  }
  add_block(m, net.block_start[id[0]], blocks.template block<6, 6>(0, 0));
  add_block(m, net.block_start[id[1]], blocks.template block<6, 6>(0, 6));
  add_block(m, net.block_start[id[2]], blocks.template block<6, 6>(6, 0));
  add_block(m, net.block_start[id[3]], blocks.template block<6, 6>(6, 6));
}

// The symmetric part of a tangent (factorised): particle matrix, particle-wall coupling
// (symmetric: walls see only kn) and the wall block.
struct Assembly {
  Sparse sym;
  Eigen::MatrixXd coupling; // dofs x 6
  Mat6 walls = Mat6::Zero();
};

// The sticking law of every contact: the tangent with no slip and no prestress.
Assembly assemble_sticking(const Network& net) {
  Assembly a{net.pattern, Eigen::MatrixXd::Zero(net.dofs(), 6)};
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    const int p = net.kept[c.clump1];
    if (c.wall >= 0) {
      const Mat7 b = wall_blocks(c, net.length[p], false).sym;
      scatter(net, k, b, a.sym);
      a.coupling.block<6, 1>(6 * p, c.wall) += b.block<6, 1>(0, 6);
      a.walls(c.wall, c.wall) += b(6, 6);
      continue;
    }
    scatter(net, k, pair_sticking(c, net.length[p], net.length[net.kept[c.clump2]]), a.sym);
  }
  return a;
}

// The geometric stiffness of every contact's force (on the particle DOFs: the walls' normals stay).
Sparse assemble_geometric(const Network& net) {
  Sparse m = net.pattern;
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    const int p = net.kept[c.clump1];
    if (c.wall >= 0)
      scatter(net, k, wall_blocks(c, net.length[p], true).nonsym, m);
    else
      scatter(net, k, pair_prestress(c, net.length[p], net.length[net.kept[c.clump2]]), m);
  }
  return m;
}

// Adds what the sliding contacts change: the symmetric part into sym, the coupling into nonsym.
void add_sliding(const Network& net, const SlipSet& sliding, double mu, Sparse* sym,
                 Sparse* nonsym) {
  for (std::size_t i = 0; i < sliding.size(); ++i) {
    const int k = sliding.contacts[i];
    const Contact& c = net.contacts[k];
    const PairBlocks b =
        pair_sliding(c, net.length[net.kept[c.clump1]], net.length[net.kept[c.clump2]],
                     sliding.fraction[i], sliding.direction[i], mu);
    if (sym)
      scatter(net, k, b.sym, *sym);
    if (nonsym)
      scatter(net, k, b.nonsym, *nonsym);
  }
}

// to += from, both on the network's pattern.
void add_values(Sparse& to, const Sparse& from) {
  Eigen::Map<Eigen::VectorXd>(to.valuePtr(), to.nonZeros()) +=
      Eigen::Map<const Eigen::VectorXd>(from.valuePtr(), from.nonZeros());
}

// Fixes DOF d at zero: its row and column are cleared and, in the factorised matrix, its diagonal
// set to `diagonal` (the pattern stays, so the symbolic analysis is reused).
void constrain(Sparse& m, int d, double diagonal) {
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  double* v = m.valuePtr();
  for (int e = outer[d]; e < outer[d + 1]; ++e) {
    const int r = inner[e];
    v[e] = (r == d) ? diagonal : 0.0;
    const int* pos = std::lower_bound(inner + outer[r], inner + outer[r + 1], d);
    if (r != d)
      v[pos - inner] = 0.0;
  }
}

// Null directions of each clump's own block: a clump mode that no contact resists (the twist of a
// clump held by two contacts, the spin of a frictionless sphere) is a null vector of the whole
// matrix. Returns one coordinate per direction, chosen by pivoted QR so that fixing them removes
// exactly those directions.
std::vector<int> local_floppy(const Network& net, const Sparse& sym, int free_per_clump) {
  std::vector<int> out;
  for (int k = 0; k < net.clumps(); ++k) {
    const Eigen::MatrixXd block =
        read_block(sym, net.block_start[k]).topLeftCorner(free_per_clump, free_per_clump);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(block);
    const double scale = eig.eigenvalues().maxCoeff();
    int nulls = 0;
    while (nulls < free_per_clump && eig.eigenvalues()[nulls] <= floppy_tolerance * scale)
      ++nulls;
    if (nulls == 0)
      continue;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(
        eig.eigenvectors().leftCols(nulls).transpose());
    for (int i = 0; i < nulls; ++i)
      out.push_back(6 * k + qr.colsPermutation().indices()[i]);
  }
  return out;
}

// Supernodal Cholesky factor (CHOLMOD) of the symmetric part, analysed once for the network's
// pattern and refactorised per slip set. Its pivots expose the floppy modes. LL' stops at the
// first non-positive pivot, so after such a failure the matrix is factorised once more with its
// diagonal raised by floppy_shift (far below floppy_tolerance): that pass goes through every
// pivot and finds all floppy modes at once. A shifted factor only detects; it never solves.
class CholeskyFactor {
public:
  CholeskyFactor() {
    cholmod_start(&common_);
    common_.print = 0;
    common_.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~CholeskyFactor() {
    if (factor_)
      cholmod_free_factor(&factor_, &common_);
    for (cholmod_dense** d : {&x_, &y_, &e_})
      if (*d)
        cholmod_free_dense(d, &common_);
    cholmod_finish(&common_);
  }
  CholeskyFactor(const CholeskyFactor&) = delete;
  CholeskyFactor& operator=(const CholeskyFactor&) = delete;

  // Factorises m (its upper triangle); returns the DOFs whose pivot is not positive or below
  // floppy_tolerance times their diagonal entry. Empty: m is positive definite and factorised.
  // `detect`: after a stop, run the shifted pass. It misses near-mechanisms spread so widely that
  // the shift adds more than the tolerance to their pivot; those come one per call.
  std::vector<int> factorize(Sparse& m, bool detect) {
    std::vector<int> floppy = numeric(m);
    if (factor_->minor == factor_->n || !detect)
      return floppy;
    std::vector<std::pair<double*, double>> diagonal;
    for (int d = 0; d < m.cols(); ++d) {
      double& v = m.coeffRef(d, d);
      diagonal.emplace_back(&v, v);
      v *= 1.0 + floppy_shift;
    }
    const std::vector<int> shifted = numeric(m);
    for (const auto& [entry, value] : diagonal)
      *entry = value;
    for (int d : shifted)
      if (std::find(floppy.begin(), floppy.end(), d) == floppy.end())
        floppy.push_back(d);
    return floppy;
  }

  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const {
    // All columns at once (the supernodal solve reads the factor once for them; column by column
    // took 1.6x as long), into workspace kept across solves: allocating the result afresh per
    // GMRES iteration cost a page fault per page.
    cholmod_dense d{};
    d.nrow = d.d = b.rows();
    d.ncol = b.cols();
    d.nzmax = b.size();
    d.x = const_cast<double*>(b.data()); // read only
    d.xtype = CHOLMOD_REAL;
    d.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(CHOLMOD_A, factor_, &d, nullptr, &x_, nullptr, &y_, &e_, &common_))
      throw RunError("stiffness: CHOLMOD solve failed");
    return Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x_->x), b.rows(), b.cols());
  }

  // One column solved on a single-precision copy of the factor: half the memory traffic of the
  // double solve, which is what a supernodal solve of one column is bound by. As a preconditioner
  // it serves flexible GMRES (linear/gmres.hpp), which tolerates its rounding.
  Eigen::VectorXd solve_single(const Eigen::VectorXd& b) const {
    using Block = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
    if (!single_current_) { // made on first use: small factors never need it
      single_ = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(factor_->x),
                                                  static_cast<Eigen::Index>(factor_->xsize))
                    .cast<float>();
      single_current_ = true;
    }
    const Supernodes sn = supernodes();
    const int n = static_cast<int>(factor_->n);
    Eigen::VectorXf& y = single_work_;
    y.resize(n);
    for (int k = 0; k < n; ++k)
      y[k] = static_cast<float>(b[sn.perm[k]]);
    Eigen::VectorXf& update = single_update_;
    const auto block = [&](int s) {
      return Block(single_.data() + sn.value_start[s], sn.height(s), sn.columns(s),
                   Eigen::OuterStride<>(sn.height(s)));
    };
    for (int s = 0; s < sn.count; ++s) { // L z = P b
      const Block l = block(s);
      const int columns = sn.columns(s), below = sn.height(s) - columns;
      const int* rows = sn.rows + sn.row_start[s] + columns;
      auto z = y.segment(sn.first[s], columns);
      l.topRows(columns).triangularView<Eigen::Lower>().solveInPlace(z);
      update.noalias() = l.bottomRows(below) * z;
      for (int r = 0; r < below; ++r)
        y[rows[r]] -= update[r];
    }
    for (int s = sn.count - 1; s >= 0; --s) { // L' w = z
      const Block l = block(s);
      const int columns = sn.columns(s), below = sn.height(s) - columns;
      const int* rows = sn.rows + sn.row_start[s] + columns;
      update.resize(below);
      for (int r = 0; r < below; ++r)
        update[r] = y[rows[r]];
      auto w = y.segment(sn.first[s], columns);
      w.noalias() -= l.bottomRows(below).transpose() * update;
      l.topRows(columns).triangularView<Eigen::Lower>().transpose().solveInPlace(w);
    }
    Eigen::VectorXd x(n);
    for (int k = 0; k < n; ++k)
      x[sn.perm[k]] = y[k];
    return x;
  }

  double nonzeros() const { return common_.lnz; }
  int factorizations() const { return factorizations_; }

private:
  // The supernodal layout of the factor (CHOLMOD's arrays): supernode s holds the columns
  // first[s] .. first[s + 1] - 1, its rows are rows[row_start[s] ..] (its own columns first), and
  // its values, column-major with height(s) rows, start at value_start[s].
  struct Supernodes {
    const int *perm, *first, *row_start, *value_start, *rows;
    int count;
    int columns(int s) const { return first[s + 1] - first[s]; }
    int height(int s) const { return row_start[s + 1] - row_start[s]; }
  };

  Supernodes supernodes() const {
    return {static_cast<const int*>(factor_->Perm), static_cast<const int*>(factor_->super),
            static_cast<const int*>(factor_->pi),   static_cast<const int*>(factor_->px),
            static_cast<const int*>(factor_->s),    static_cast<int>(factor_->nsuper)};
  }

  // One numeric factorisation: the floppy pivots among the columns it completed, plus the column
  // where it stopped if it did.
  std::vector<int> numeric(Sparse& m) {
    cholmod_sparse a = view(m);
    if (!factor_)
      factor_ = cholmod_analyze(&a, &common_);
    if (factor_) {
      // CHOLMOD's own OpenMP loops ask for 4 threads (CHOLMOD_OMP_NUM_THREADS, fixed when Debian
      // built it) on any machine, and inside a serial region each of them starts its threads
      // afresh: 35,000 thread starts and 5.8 s of system time on one loose AR 2.5 path. The BLAS
      // calls carry its parallel work, so its loops run serial.
      const SerialOpenMP serial;
      cholmod_factorize(&a, factor_, &common_);
    }
    if (!factor_ || common_.status < CHOLMOD_OK || !factor_->is_super)
      throw RunError(
          fmt::format("stiffness: CHOLMOD factorisation failed (status {})", common_.status));
    ++factorizations_;
    single_current_ = false;
    const Eigen::VectorXd diagonal = m.diagonal();
    const int minor = static_cast<int>(factor_->minor);
    const Supernodes sn = supernodes();
    const double* x = static_cast<const double*>(factor_->x);
    std::vector<int> floppy;
    for (int s = 0; s < sn.count; ++s) {
      const int first = sn.first[s], height = sn.height(s);
      for (int k = first; k < std::min(sn.first[s + 1], minor); ++k) {
        const double l = x[sn.value_start[s] + (k - first) * (height + 1)];
        if (l * l < floppy_tolerance * diagonal[sn.perm[k]])
          floppy.push_back(sn.perm[k]);
      }
    }
    if (minor < static_cast<int>(factor_->n))
      floppy.push_back(sn.perm[minor]);
    return floppy;
  }

  static cholmod_sparse view(Sparse& m) {
    cholmod_sparse a{};
    a.nrow = m.rows();
    a.ncol = m.cols();
    a.nzmax = m.nonZeros();
    a.p = m.outerIndexPtr();
    a.i = m.innerIndexPtr();
    a.x = m.valuePtr();
    a.stype = 1; // upper triangle
    a.itype = CHOLMOD_INT;
    a.xtype = CHOLMOD_REAL;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    return a;
  }

  mutable cholmod_common common_;
  cholmod_factor* factor_ = nullptr;
  mutable cholmod_dense *x_ = nullptr, *y_ = nullptr, *e_ = nullptr; // cholmod_solve2 workspace
  mutable Eigen::VectorXf single_;      // the factor's values in single precision, made on demand
  mutable bool single_current_ = false; // single_ is of the present factorisation
  mutable Eigen::VectorXf single_work_, single_update_; // solve_single workspace
  int factorizations_ = 0;
};

std::string singular_tangent_message(bool prestress, const std::string& detail) {
  return fmt::format("stiffness: the {} tangent is singular ({}): {}",
                     prestress ? "prestressed" : "sliding", detail,
                     prestress ? "the contact forces' geometric stiffness leaves a mechanism "
                                 "(buckling) or the sliding contacts do"
                               : "the sliding contacts leave a mechanism that the symmetric part "
                                 "does not show");
}

// The box as the walls measure it.
struct Boundary {
  std::array<double, 3> length{}, area{}, stress{};
  std::array<double, 6> inward{};
};

Boundary boundary(const Specimen& s, const Network& net) {
  Boundary b;
  for (int a = 0; a < 3; ++a) {
    b.length[a] = s.box.length(a);
    b.area[a] = s.box.area(a);
    b.stress[a] = 0.5 * (net.wall_force[2 * a] + net.wall_force[2 * a + 1]) / b.area[a];
  }
  for (int w = 0; w < 6; ++w)
    b.inward[w] = s.box.walls[w].inward_sign();
  return b;
}

// Triaxial: the axial walls move in by strain * L / 2 each, each lateral pair keeps its stress
// (lower wall fixed: the assembly may translate freely between two force-controlled walls).
// Uniaxial: the axial walls move, the other four stay.
struct LoadCase {
  int axis;
  bool triaxial;
  auto operator<=>(const LoadCase&) const = default;
};

Vec6 strain_row(int axis, const Boundary& b) {
  Vec6 r = Vec6::Zero();
  r[2 * axis] = 1.0 / b.length[axis];
  r[2 * axis + 1] = -1.0 / b.length[axis];
  return r;
}

// The walls' conditions in a load case: the displacements of the walls that are moved or held,
// and for each free wall (the upper lateral walls of the triaxial probe) its constant-stress
// condition inward F + prestress_row . w = 0 on its generalised force F and the wall
// displacements w (the compressive force increment is the stress times the area increment, which
// counts only with prestress).
struct WallConditions {
  Vec6 prescribed = Vec6::Zero(); // zero on the free walls
  std::vector<int> free;
  std::vector<Vec6> prestress_row; // per free wall
};

// `wall_stiffness`: a diagonal entry that is not positive marks a wall without load-bearing
// contacts, which cannot be held at constant stress.
WallConditions wall_conditions(const Mat6& wall_stiffness, const LoadCase& load, double strain,
                               bool prestress, const Boundary& b) {
  WallConditions c;
  const double h = 0.5 * strain * b.length[load.axis];
  for (int w = 0; w < 6; ++w) {
    const int axis = w / 2;
    const bool lower = w % 2 == 0;
    if (axis == load.axis)
      c.prescribed[w] = lower ? h : -h;
    if (axis == load.axis || !load.triaxial || lower)
      continue;
    if (wall_stiffness(w, w) <= 0.0)
      throw RunError(fmt::format("stiffness: the {} wall touches no load-bearing clump, so the "
                                 "constant-stress boundary of the {} probe is undetermined",
                                 wall_name(w), axis_name(load.axis)));
    Vec6 row = Vec6::Zero();
    if (prestress)
      for (int a = 0; a < 3; ++a)
        if (a != axis)
          row += b.stress[axis] * b.area[axis] * strain_row(a, b);
    c.free.push_back(w);
    c.prestress_row.push_back(row);
  }
  return c;
}

// The wall displacements of a load case on the condensed wall stiffness s (generalised wall
// forces s w with the particles in equilibrium).
Vec6 wall_displacements(const Mat6& s, const WallConditions& c, const Boundary& b) {
  Mat6 a = Mat6::Identity();
  Vec6 rhs = c.prescribed;
  for (std::size_t i = 0; i < c.free.size(); ++i) {
    const int w = c.free[i];
    a.row(w) = b.inward[w] * s.row(w) + c.prestress_row[i].transpose();
  }
  return a.fullPivLu().solve(rhs);
}

struct Increment {
  Vec3 strain, stress; // compression positive
};

// The increments of the box's strain and stress for the wall displacements w and the generalised
// wall forces f.
Increment increments(const Vec6& w, const Vec6& f, bool prestress, const Boundary& b) {
  Increment inc;
  for (int a = 0; a < 3; ++a) {
    inc.strain[a] = strain_row(a, b).dot(w);
    inc.stress[a] =
        0.5 * (b.inward[2 * a] * f[2 * a] + b.inward[2 * a + 1] * f[2 * a + 1]) / b.area[a];
  }
  // d(F / A) = dF / A - sigma dA / A with dA / A = -(the two other strains).
  if (prestress)
    for (int a = 0; a < 3; ++a)
      inc.stress[a] += b.stress[a] * (inc.strain.sum() - inc.strain[a]);
  return inc;
}

// The no-slip tangent's response to unit wall displacements: condensed wall stiffness S
// (generalised wall forces per wall displacement, particles in equilibrium) and the particle DOFs
// per wall displacement.
struct Response {
  Mat6 walls = Mat6::Zero();
  Eigen::MatrixXd particles; // dofs x 6, scaled DOFs
  int floppy = 0;
};

// One load case solved on one tangent.
struct CaseSolution {
  Vec6 walls = Vec6::Zero(), forces = Vec6::Zero(); // wall displacements, generalised forces
  Eigen::VectorXd particles;                        // scaled DOFs
  int floppy = 0;
};

// Iterative solves of the non-symmetric tangents: the Cholesky factor of a symmetric part is the
// preconditioner. With the current slip set's own factor GMRES needs a few iterations per sliding
// contact cluster; a factor from an earlier increment of the path still serves, more slowly.
constexpr GmresOptions gmres_options{1e-6, 50, 150};
// A Newton step is solved at least to this relative residual of its own right-hand side.
constexpr double newton_step_tolerance = 0.1;
// A solve that needed more iterations than this refreshes the factor for the next one.
constexpr int refresh_iterations = 40;

class Solver {
public:
  // `single_from`: factors with at least this many non-zeros precondition in single precision.
  Solver(const Network& net, const Material& material, bool rotation_locked,
         std::size_t single_from)
      : net_(net), mu_(material.friction), rotation_locked_(rotation_locked),
        single_from_(single_from) {}

  // The network's contacts moved on (an increment of the path): the no-slip response is stale;
  // the factor stays, as the preconditioner of the next solves, and so do the last solutions, as
  // the start of the next ones.
  void network_advanced() {
    no_slip_.reset();
    sticking_.reset();
    geometric_.reset();
    assembled_ = false;
    factor_current_ = false;
  }

  // The no-slip tangent's response to every wall, by direct solves on its own factor.
  const Response& no_slip() {
    if (no_slip_)
      return *no_slip_;
    if (!factor_of(SlipSet{}))
      factorize(SlipSet{});
    assemble(SlipSet{});
    Response r;
    r.particles = factor_.solve(-assembly_.coupling);
    r.walls = assembly_.walls + assembly_.coupling.transpose() * r.particles;
    r.floppy = floppy_;
    return *(no_slip_ = std::move(r));
  }

  // Load case `load` on the tangent of slip set `sliding` (with the geometric stiffness if
  // `prestress`). The no-slip tangent comes from no_slip(); every other one is solved in a single
  // column: the particle DOFs bordered by the free walls' displacements and their constant-stress
  // conditions, so that each GMRES iteration is one single-column Cholesky solve (7.9 ms on the
  // loose 4000-clump AR 2.5 specimen, where the four wall columns of a triaxial probe took
  // 17.4 ms).
  //
  // `newton`: instead a Newton step from this load case's last solution v on the equations that
  // v's own slip set `sliding` defines: (A + E) dv = rhs - A v, where E is how the sliding
  // fractions and directions of the contacts that reach the limit within the step move with v
  // (SlipSet::change). Plain iteration (v <- A^-1 rhs) converges only linearly in them.
  CaseSolution solve_case(const SlipSet& sliding, bool prestress, const LoadCase& load,
                          double strain, const Boundary& b, bool newton = false) {
    if (!factored_)
      factorize(sliding);
    if (sliding.size() == 0 && !prestress) {
      const Response& r = no_slip();
      CaseSolution out;
      out.walls =
          wall_displacements(r.walls, wall_conditions(r.walls, load, strain, prestress, b), b);
      out.forces = r.walls * out.walls;
      out.particles = r.particles * out.walls;
      out.floppy = floppy_;
      return out;
    }
    if (stale_ && !factor_of(sliding))
      factorize(sliding);
    Eigen::VectorXd& v = guess(load, strain, b);
    for (;;) {
      assemble(sliding);
      const WallConditions c = wall_conditions(assembly_.walls, load, strain, prestress, b);
      Bordered system = bordered(sliding, prestress, c, b);
      const int n = net_.dofs(), m = static_cast<int>(c.free.size());
      const auto apply = [&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd {
        Eigen::MatrixXd out(n + m, z.cols());
        out.topRows(n) = system.k * z.topRows(n) + system.free_coupling * z.bottomRows(m);
        out.bottomRows(m) = system.d * z.topRows(n) + system.e * z.bottomRows(m);
        return out;
      };
      // Block elimination of the free walls on the factor: M = [S C_F; D E] is inverted with
      // S^-1 and the Schur complement E - D S^-1 C_F.
      const Eigen::MatrixXd z_free = solved_coupling_(Eigen::all, c.free);
      const Eigen::MatrixXd schur = system.e - system.d * z_free;
      const Eigen::FullPivLU<Eigen::MatrixXd> schur_lu(schur);
      const auto precondition = [&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd {
        Eigen::MatrixXd out(n + m, z.cols());
        if (factor_.nonzeros() >= static_cast<double>(single_from_))
          for (Eigen::Index j = 0; j < z.cols(); ++j)
            out.col(j).head(n) = factor_.solve_single(z.col(j).head(n));
        else
          out.topRows(n) = factor_.solve(z.topRows(n));
        if (m > 0) {
          out.bottomRows(m) = schur_lu.solve(z.bottomRows(m) - system.d * out.topRows(n));
          out.topRows(n) -= z_free * out.bottomRows(m);
        }
        return out;
      };
      GmresOptions options = gmres_options;
      Eigen::MatrixXd x = v;
      if (newton) {
        // The step's residual needs only the accuracy that the plain solve's answer has.
        const double norm = system.rhs.norm();
        system.rhs -= apply(v);
        options.tolerance = std::clamp(gmres_options.tolerance * norm / system.rhs.norm(),
                                       gmres_options.tolerance, newton_step_tolerance);
        add_crossing_changes(sliding, system.k);
        x.setZero();
      }
      const GmresResult g = gmres(apply, precondition, system.rhs, x, options);
      gmres_iterations_ += g.iterations;
      if (g.converged)
        stale_ = g.iterations > refresh_iterations;
      else if (factor_of(sliding))
        x = solve_lu(system, prestress);
      if (g.converged || factor_of(sliding)) {
        if (newton)
          v += x.col(0);
        else
          v = x.col(0);
        CaseSolution out;
        out.walls = c.prescribed;
        for (int i = 0; i < m; ++i)
          out.walls[c.free[i]] = v[n + i];
        out.particles = v.head(n);
        out.forces = assembly_.walls * out.walls + assembly_.coupling.transpose() * out.particles;
        out.floppy = floppy_;
        return out;
      }
      factorize(sliding);
    }
  }

  int factorizations() const { return factor_.factorizations(); }
  double factor_nonzeros() const { return factor_.nonzeros(); }
  int gmres_iterations() const { return gmres_iterations_; }
  int lu_factorizations() const { return lu_factorizations_; }

private:
  // A load case's bordered system [K C_F; D E] [x; w_F] = rhs: K the whole particle tangent, C_F
  // the particle-wall coupling of the free walls, D and E their constant-stress rows.
  struct Bordered {
    Sparse k;
    Eigen::MatrixXd free_coupling, d, e;
    Eigen::VectorXd rhs;
  };

  Bordered bordered(const SlipSet& sliding, bool prestress, const WallConditions& c,
                    const Boundary& b) {
    const int n = net_.dofs(), m = static_cast<int>(c.free.size());
    Bordered s{tangent(sliding, prestress), assembly_.coupling(Eigen::all, c.free),
               Eigen::MatrixXd(m, n), Eigen::MatrixXd(m, m), Eigen::VectorXd(n + m)};
    s.rhs.head(n) = -assembly_.coupling * c.prescribed;
    for (int i = 0; i < m; ++i) {
      const int w = c.free[i];
      const Vec6 row = b.inward[w] * assembly_.walls.row(w).transpose() + c.prestress_row[i];
      s.d.row(i) = b.inward[w] * s.free_coupling.col(i).transpose();
      for (int j = 0; j < m; ++j)
        s.e(i, j) = row[c.free[j]];
      s.rhs[n + i] = -row.dot(c.prescribed);
    }
    return s;
  }

  // Where GMRES starts for `load`: its last solution on this solver, else the no-slip one.
  Eigen::VectorXd& guess(const LoadCase& load, double strain, const Boundary& b) {
    const auto found = guesses_.find(load);
    if (found != guesses_.end())
      return found->second;
    const Response& r = no_slip();
    const WallConditions c = wall_conditions(r.walls, load, strain, false, b);
    const Vec6 w = wall_displacements(r.walls, c, b);
    Eigen::VectorXd v(net_.dofs() + c.free.size());
    v.head(net_.dofs()) = r.particles * w;
    for (std::size_t i = 0; i < c.free.size(); ++i)
      v[net_.dofs() + i] = w[c.free[i]];
    return guesses_[load] = std::move(v);
  }

  bool factor_of(const SlipSet& sliding) const {
    return factor_current_ && factored_slip_ == sliding;
  }

  // The whole tangent of `sliding` (after assemble(sliding)), fixed DOFs constrained.
  Sparse tangent(const SlipSet& sliding, bool prestress) {
    Sparse k = prestress ? geometric() : net_.pattern;
    add_sliding(net_, sliding, mu_, nullptr, &k);
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d])
        constrain(k, d, 0.0);
    add_values(k, assembly_.sym);
    return k;
  }

  // The parts of the present state's tangent that no slip set changes, assembled once per state.
  const Assembly& sticking() {
    if (!sticking_)
      sticking_ = assemble_sticking(net_);
    return *sticking_;
  }
  const Sparse& geometric() {
    if (!geometric_)
      geometric_ = assemble_geometric(net_);
    return *geometric_;
  }

  // Adds E of solve_case's Newton step to the particle tangent k.
  void add_crossing_changes(const SlipSet& sliding, Sparse& k) const {
    Sparse e = net_.pattern;
    for (std::size_t i = 0; i < sliding.size(); ++i) {
      const int contact = sliding.contacts[i];
      const Contact& c = net_.contacts[contact];
      const Mat3x12 map =
          pair_map(c, net_.length[net_.kept[c.clump1]], net_.length[net_.kept[c.clump2]]);
      scatter(net_, contact, Mat12(map.transpose() * sliding.change[i] * map), e);
    }
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d])
        constrain(e, d, 0.0);
    add_values(k, e);
  }

  // A near-mechanism of the tangent that GMRES does not get through even on the slip set's own
  // factor: sparse LU of the whole bordered matrix.
  Eigen::VectorXd solve_lu(const Bordered& s, bool prestress) {
    const int n = net_.dofs(), m = static_cast<int>(s.e.rows());
    std::vector<Eigen::Triplet<double>> entries;
    for (int j = 0; j < n; ++j)
      for (Sparse::InnerIterator it(s.k, j); it; ++it)
        entries.emplace_back(it.row(), j, it.value());
    for (int i = 0; i < m; ++i) {
      for (int d = 0; d < n; ++d)
        if (s.free_coupling(d, i) != 0.0) {
          entries.emplace_back(d, n + i, s.free_coupling(d, i));
          entries.emplace_back(n + i, d, s.d(i, d));
        }
      for (int j = 0; j < m; ++j)
        entries.emplace_back(n + i, n + j, s.e(i, j));
    }
    Sparse a(n + m, n + m);
    a.setFromTriplets(entries.begin(), entries.end());
    Eigen::UmfPackLU<Sparse> lu(a);
    ++lu_factorizations_;
    if (lu.info() != Eigen::Success)
      throw RunError(singular_tangent_message(
          prestress, fmt::format("UMFPACK status {}", lu.umfpackFactorizeReturncode())));
    Eigen::VectorXd x = lu.solve(s.rhs);
    // UMFPACK flags only exact zero pivots; a near-mechanism shows as a residual.
    const double residual = (a * x - s.rhs).norm() / s.rhs.norm();
    if (!(residual < lu_residual_tolerance))
      throw RunError(
          singular_tangent_message(prestress, fmt::format("LU residual {:.2g}", residual)));
    return x;
  }

  // The symmetric part of slip set `sliding` with the fixed DOFs constrained.
  void assemble(const SlipSet& sliding) {
    if (assembled_ && sliding == assembled_slip_)
      return;
    assembly_ = sticking();
    add_sliding(net_, sliding, mu_, &assembly_.sym, nullptr);
    diagonal_ = assembly_.sym.diagonal().mean();
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d])
        fix_in_assembly(d);
    assembled_ = true;
    assembled_slip_ = sliding;
  }

  void fix_in_assembly(int d) {
    constrain(assembly_.sym, d, diagonal_);
    assembly_.coupling.row(d).setZero();
  }

  // Assembles and factorises the symmetric part of slip set `sliding`, finding its floppy modes
  // afresh.
  void factorize(const SlipSet& sliding) {
    const int n = net_.dofs();
    fixed_.assign(n, 0);
    floppy_ = 0;
    assembled_ = false;
    assemble(sliding);
    const auto fix = [&](int d) {
      fixed_[d] = 1;
      fix_in_assembly(d);
      for (auto& [load, v] : guesses_)
        v[d] = 0.0;
    };
    // Rotation-locked clumps keep their orientation, as the time stepper does.
    const int free_per_clump = rotation_locked_ ? 3 : 6;
    for (int d : local_floppy(net_, assembly_.sym, free_per_clump)) {
      fix(d);
      ++floppy_;
    }
    if (rotation_locked_)
      for (int d = 0; d < n; ++d)
        if (d % 6 >= 3)
          fix(d);
    bool detect = true;
    for (int round = 0;; ++round) {
      const std::vector<int> floppy = factor_.factorize(assembly_.sym, detect);
      if (floppy.empty())
        break;
      detect = floppy.size() > 1; // the shifted pass found more than the stop: worth repeating
      if (round == max_floppy_rounds)
        throw RunError(fmt::format("stiffness: still singular after fixing {} floppy modes in {} "
                                   "rounds: more near-mechanisms than the pivot test resolves",
                                   floppy_, round + 1));
      for (int d : floppy) {
        fix(d);
        ++floppy_;
      }
    }
    // S^-1 C of every wall, for the block elimination of the free walls in solve_case.
    solved_coupling_ = factor_.solve(assembly_.coupling);
    factored_ = factor_current_ = true;
    stale_ = false;
    factored_slip_ = sliding;
  }

  const Network& net_;
  double mu_;
  bool rotation_locked_;
  std::size_t single_from_;
  CholeskyFactor factor_;
  bool factored_ = false;       // factor_ holds a factorisation
  bool factor_current_ = false; // ... of the network's present state
  bool stale_ = false;          // the last solve on it was slow: refactorise before the next
  SlipSet factored_slip_;
  Eigen::MatrixXd solved_coupling_; // dofs x 6: the factor applied to the coupling
  Assembly assembly_;
  double diagonal_ = 0.0; // of the fixed DOFs in assembly_.sym
  bool assembled_ = false;
  SlipSet assembled_slip_;
  std::vector<char> fixed_;
  int floppy_ = 0;
  std::optional<Response> no_slip_;
  std::optional<Assembly> sticking_;
  std::optional<Sparse> geometric_;
  std::map<LoadCase, Eigen::VectorXd> guesses_; // the last solution of each load case
  int gmres_iterations_ = 0, lu_factorizations_ = 0;
};

// Relative displacement d of a contact's point (body 1 minus body 2, or minus the wall) for the
// scaled particle displacements x and the wall displacements w; the contact law acts on it.
Vec3 contact_displacement(const Network& net, const Contact& c, const Eigen::VectorXd& x,
                          const Vec6& w) {
  const int p = net.kept[c.clump1];
  Vec3 d = point_map(c.arm1, net.length[p]) * x.segment<6>(6 * p);
  if (c.wall >= 0)
    return d - w[c.wall] * Vec3::Unit(c.wall / 2);
  const int q = net.kept[c.clump2];
  return d - point_map(c.arm2, net.length[q]) * x.segment<6>(6 * q);
}

// The load parameter in (0, 1) at which a contact's elastic trial shear a - l b reaches the
// Coulomb cap c + l e, given that it is below it at 0 and above it at 1 (one crossing).
double limit_crossing(const Vec3& a, const Vec3& b, double c, double e) {
  double below = 0.0, above = 1.0;
  for (int i = 0; i < 60; ++i) { // bisection to rounding: robust where the quadratic degenerates
    const double l = 0.5 * (below + above);
    ((a - l * b).norm() > c + l * e ? above : below) = l;
  }
  return 0.5 * (below + above);
}

// The derivative of the step's contact law of a contact that reaches the limit within the step at
// the load parameter `reached` (elastic trial shear `trial`, cap rate `cap_rate`, shear w there):
// its sliding fraction f = 1 - reached and direction t = w / |w| move with d. The force on body 1
// is -K(f, t) d with K d = kn n (n.d) + kt P d - f kt t (t.d) - f mu kn t (n.d); with
// g = kt t.d + mu kn n.d its derivative is -(K + E) with
//   E = -g t (df/dd)^T - f (g I + kt t d^T) dt/dd,
// where reached solves |s0 - reached trial| = mu fn + reached cap_rate.
Mat3 crossing_change(const Contact& c, const Vec3& d, const Vec3& trial, double cap_rate,
                     double reached, const Vec3& w, double mu) {
  const Vec3 t = w.normalized();
  const double speed = t.dot(trial) + cap_rate; // -d(|w| - cap)/d(reached): < 0 at a crossing
  if (!(std::abs(speed) > limit_tolerance * (trial.norm() + std::abs(cap_rate))))
    return Mat3::Zero(); // a grazing crossing: no derivative to speak of
  const Mat3 tangential = Mat3::Identity() - c.normal * c.normal.transpose();
  const Vec3 reached_d = -reached * (c.kt * t + mu * c.kn * c.normal) / speed;
  const Mat3 w_d = -trial * reached_d.transpose() - reached * c.kt * tangential;
  const Mat3 t_d = (Mat3::Identity() - t * t.transpose()) * w_d / w.norm();
  const double g = c.kt * t.dot(d) + mu * c.kn * c.normal.dot(d);
  const double f = 1.0 - reached;
  return g * t * reached_d.transpose() -
         f * (g * Mat3::Identity() + c.kt * t * d.transpose()) * t_d;
}

// A contact below the limit that the step's relative displacement d carries past it: the fraction
// of the step it slides for, its slip direction (its shear where it reaches the limit) and how
// its law moves with d (crossing_change). None where it sticks through the step or opens (which
// advance_contact handles).
struct Crossing {
  double fraction;
  Vec3 direction;
  Mat3 change;
};

std::optional<Crossing> crossing(const Contact& c, const Vec3& d, double mu) {
  const double normal_motion = c.normal.dot(d);
  const Vec3 trial = c.kt * (d - normal_motion * c.normal);
  const double cap = mu * c.fn, cap_rate = mu * c.kn * normal_motion;
  if (cap + cap_rate <= 0.0 || (c.shear - trial).norm() <= cap + cap_rate)
    return std::nullopt;
  const double reached = limit_crossing(c.shear, trial, cap, cap_rate);
  const Vec3 w = c.shear - reached * trial;
  return Crossing{1.0 - reached, w.normalized(),
                  crossing_change(c, d, trial, cap_rate, reached, w, mu)};
}

// The slip set that the step x implies. A contact at the limit slides for the whole step where x
// loads it further: the elastic trial shear along the slip direction grows faster than mu dFn
// (neutral loading, within rounding, sticks). With `within_step` (the finite increments of the
// followed path) a contact below the limit that the step's elastic trial carries past it slides
// for the part of the step after it reaches the limit, along its shear there: the step's tangent
// is then the average of the two laws over the step, as the return mapping of advance_contact
// has it, instead of sticking for the whole step and sliding only from the next one.
SlipSet slip_set(const Network& net, const Eigen::VectorXd& x, double mu, bool within_step) {
  SlipSet out;
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    if (c.wall >= 0 || c.kt == 0.0 || (!c.at_limit && !within_step))
      continue;
    const Vec3 d = contact_displacement(net, c, x, Vec6::Zero()); // pair contacts only
    const double normal_motion = c.normal.dot(d);
    if (c.at_limit) {
      const Vec3 t = c.shear.normalized();
      const double shear_rate = -c.kt * t.dot(d);
      const double cap_rate = mu * c.kn * normal_motion;
      if (shear_rate - cap_rate > limit_tolerance * (std::abs(shear_rate) + std::abs(cap_rate)))
        out.add(k, 1.0, t);
      continue;
    }
    if (const std::optional<Crossing> x = crossing(c, d, mu))
      out.add(k, x->fraction, x->direction, x->change);
  }
  return out;
}

// Two slip sets that slide the same contacts by the same fractions, within this, give the same
// tangent to well below the accuracy of the path (a fraction of 1e-4 of one contact's kt).
constexpr double slip_tolerance = 1e-4;

// The largest difference in sliding fraction between two slip sets (a contact absent from one
// slides for none of the step there), and between the slip directions of the contacts that both
// slide for more than the tolerance.
double slip_difference(const SlipSet& a, const SlipSet& b) {
  double most = 0.0;
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a.contacts[i] < b.contacts[j])) {
      most = std::max(most, a.fraction[i++]);
    } else if (i == a.size() || b.contacts[j] < a.contacts[i]) {
      most = std::max(most, b.fraction[j++]);
    } else {
      most = std::max(most, std::abs(a.fraction[i] - b.fraction[j]));
      if (std::min(a.fraction[i], b.fraction[j]) > slip_tolerance)
        most = std::max(most, (a.direction[i] - b.direction[j]).norm());
      ++i, ++j;
    }
  }
  return most;
}

bool same_slip(const SlipSet& a, const SlipSet& b) {
  return slip_difference(a, b) <= slip_tolerance;
}

// The sliding fractions of a path increment converge only linearly (each iteration moves the
// crossing points of the contacts that reach the limit), and contacts loaded neutrally at the
// limit can alternate between two sets that differ by one contact. The increment counts as
// converged when its stress and strain increments change by less than this, relative to the
// largest of each, from one iteration to the next. On the loose 4000-clump AR 2.5 specimen 1e-5
// instead moved G0 by 6e-5 at 1.4 times the cost, far below the path's discretisation error.
constexpr double answer_tolerance = 1e-4;

double answer_change(const Increment& a, const Increment& b) {
  return std::max((a.stress - b.stress).cwiseAbs().maxCoeff() / b.stress.cwiseAbs().maxCoeff(),
                  (a.strain - b.strain).cwiseAbs().maxCoeff() / b.strain.cwiseAbs().maxCoeff());
}

struct LoadAnswer {
  Increment no_slip, answer;
  SlipSet sliding;
  int iterations = 0;
  bool converged = true;
  double change = 0.0; // of the answer in the last iteration (answer_change)
  int floppy = 0;
};

// Iterates the slip set of one load case from `start` until it reproduces itself (no_slip is
// left empty). `walls` and `particles` receive the displacements of the final set.
LoadAnswer iterate_slip(Solver& solver, const Network& net, const Boundary& b, const LoadCase& load,
                        double strain, bool prestress, SlipSet start, double mu, bool within_step,
                        Vec6* walls = nullptr, Eigen::VectorXd* particles = nullptr) {
  LoadAnswer p;
  Increment previous;
  std::vector<SlipSet> seen;
  p.sliding = std::move(start);
  // Within a step, Newton steps after the first solve (see Solver::solve_case) while they bring
  // the answer closer each time. The problem is only piecewise smooth (contacts join and leave the
  // sliding set), and on a loose 4000-clump AR 1.5 specimen Newton alone wandered off and then
  // diverged to sets no factor could take; from the first step that changes the answer more than
  // the one before, plain iterations finish the increment.
  bool newton = within_step;
  for (;; ++p.iterations) {
    CaseSolution c =
        solver.solve_case(p.sliding, prestress, load, strain, b, newton && p.iterations > 0);
    p.answer = increments(c.walls, c.forces, prestress, b);
    p.floppy = c.floppy;
    SlipSet next = slip_set(net, c.particles, mu, within_step);
    if (walls)
      *walls = c.walls;
    if (particles)
      *particles = std::move(c.particles);
    const double last_change = p.change;
    p.change = p.iterations > 0 ? answer_change(previous, p.answer) : 0.0;
    newton = newton && (p.iterations < 2 || p.change < last_change);
    // A Newton iterate solves its set's equations only once the steps stop changing the answer,
    // and its sets may repeat meanwhile; a plain one reproduces its set at the fixed point.
    if (within_step ? p.iterations > 0 && p.change <= answer_tolerance : same_slip(next, p.sliding))
      return p;
    previous = p.answer;
    seen.push_back(p.sliding);
    if (p.iterations == max_slip_iterations ||
        (!within_step && std::find_if(seen.begin(), seen.end(), [&](const SlipSet& s) {
                           return same_slip(s, next);
                         }) != seen.end())) {
      p.converged = false;
      return p;
    }
    p.sliding = std::move(next);
  }
}

// The no-slip answer, then the slip set iterated from `start` (displacements as iterate_slip).
LoadAnswer solve_load(Solver& solver, const Network& net, const Boundary& b, const LoadCase& load,
                      double strain, bool prestress, SlipSet start, double mu,
                      Vec6* walls = nullptr, Eigen::VectorXd* particles = nullptr) {
  const CaseSolution plain = solver.solve_case(SlipSet{}, prestress, load, strain, b);
  const Increment no_slip = increments(plain.walls, plain.forces, prestress, b);
  LoadAnswer p = iterate_slip(solver, net, b, load, strain, prestress, std::move(start), mu, false,
                              walls, particles);
  p.no_slip = no_slip;
  return p;
}

// Advances one contact by its contact-point displacement d with the laws of the time stepper:
// Hertz on the new overlap, the Mindlin shear carried by kt of the solved tangent and capped at
// mu Fn (a contact that opens loses its force and stiffness). Returns true when it reached the
// cap in this increment.
bool advance_contact(Contact& c, const Vec3& d, const Material& material) {
  const double normal_motion = c.normal.dot(d);
  c.overlap += normal_motion;
  const auto normal = contact::hertz_normal(material.effective_young(), c.radius, c.overlap);
  c.fn = normal.force;
  c.kn = normal.stiffness;
  if (c.kt == 0.0)
    return false; // frictionless: walls, or a specimen without friction
  const double mu = material.friction;
  c.shear = contact::mindlin_update(c.shear, d - normal_motion * c.normal, c.kt, mu, c.fn).force;
  c.kt = c.fn > 0.0 ? contact::mindlin_stiffness(material.effective_shear(), normal.contact_radius)
                    : 0.0;
  const bool was_at_limit = c.at_limit;
  c.at_limit = c.fn > 0.0 && c.shear.norm() >= mu * c.fn * (1.0 - limit_tolerance);
  return c.at_limit && !was_at_limit;
}

// Advances every contact of `net` by the increment (scaled particle displacements x, wall
// displacements w) and rebuilds its at-limit set.
void advance_contacts(Network& net, const Vec6& w, const Eigen::VectorXd& x,
                      const Material& material) {
  net.at_limit.clear();
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    Contact& c = net.contacts[k];
    advance_contact(c, contact_displacement(net, c, x, w), material);
    if (c.at_limit)
      net.at_limit.push_back(k);
  }
}

// How many contacts the increment would carry to the Coulomb cap (net unchanged).
int contacts_reaching_limit(const Network& net, const Vec6& w, const Eigen::VectorXd& x,
                            const Material& material) {
  int reached = 0;
  for (const Contact& c : net.contacts) {
    Contact trial = c;
    reached += advance_contact(trial, contact_displacement(net, c, x, w), material);
  }
  return reached;
}

struct PathAnswer {
  LevelResult fit;             // least-squares and secant moduli over the path, as the probe fits
  std::size_t max_sliding = 0; // largest sliding set of an increment
  int increments = 0;
  bool converged = true;
  double unconverged_change = 0.0; // the largest last answer change of an unconverged increment
  int factorizations = 0, gmres_iterations = 0, lu_factorizations = 0; // its cost
};

// The triaxial probe followed in `steps` equal increments to `strain`: each is solved on the
// tangent of the contact state the previous ones left (sliding set iterated), so contacts that
// are near the Coulomb limit and reach it during the probe slide from then on, as in the dynamic
// probe; the curve is fitted exactly like the dynamic one.
PathAnswer follow_probe(const Network& start, const Boundary& b, int axis, double strain, int steps,
                        const Material& material, bool rotation_locked, bool prestress,
                        std::size_t single_from) {
  Network net = start;
  PathAnswer out;
  std::vector<ProbePoint> curve(1);
  for (int a = 0; a < 3; ++a)
    curve[0].stress[a] = b.stress[a];
  SlipSet sliding;
  // One solver for the whole path: its last factor preconditions the next increment's solves.
  Solver solver(net, material, rotation_locked, single_from);
  for (int s = 1; s <= steps; ++s) {
    Vec6 w;
    Eigen::VectorXd x;
    const LoadAnswer p = iterate_slip(solver, net, b, {axis, true}, strain / steps, prestress,
                                      sliding, material.friction, true, &w, &x);
    out.converged = out.converged && p.converged;
    if (!p.converged)
      out.unconverged_change = std::max(out.unconverged_change, p.change);
    out.max_sliding = std::max(out.max_sliding, p.sliding.size());
    ProbePoint point = curve.back();
    for (int a = 0; a < 3; ++a) {
      point.strain[a] += p.answer.strain[a];
      point.stress[a] += p.answer.stress[a];
    }
    const auto lat = std::array<int, 2>{(axis + 1) % 3, (axis + 2) % 3};
    point.gamma = point.strain[axis] - 0.5 * (point.strain[lat[0]] + point.strain[lat[1]]);
    curve.push_back(point);
    advance_contacts(net, w, x, material);
    solver.network_advanced();
    sliding = slip_set(net, x, material.friction, true); // the next increment starts from it
    ++out.increments;
  }
  out.factorizations = solver.factorizations();
  out.gmres_iterations = solver.gmres_iterations();
  out.lu_factorizations = solver.lu_factorizations();
  out.fit = fit_probe(curve, axis, std::abs(curve.back().gamma));
  return out;
}

struct Moduli {
  double g0, nu0;
};

Moduli moduli(const Increment& inc, int axis) {
  const double lateral = inc.strain.sum() - inc.strain[axis];
  const double gamma = inc.strain[axis] - 0.5 * lateral;
  return {0.5 * inc.stress[axis] / gamma, -lateral / (2.0 * inc.strain[axis])};
}

} // namespace

void check_stiffness_options(const StiffnessOptions& o) {
  std::vector<int> axes = o.axes;
  std::sort(axes.begin(), axes.end());
  if (std::adjacent_find(axes.begin(), axes.end()) != axes.end() ||
      std::any_of(axes.begin(), axes.end(), [](int a) { return a < 0 || a > 2; }))
    throw InputError("--axes", "must be distinct axes x, y, z");
  if (!std::isfinite(o.strain) || o.strain == 0.0 || std::abs(o.strain) > 1e-3)
    throw InputError("stiffness.strain",
                     fmt::format("must be non-zero with magnitude at most 1e-3, got {}", o.strain));
  if (o.path_steps < 0 || o.path_steps == 1 || o.path_steps > 1000)
    throw InputError("stiffness.path_steps",
                     fmt::format("must be 0 (tangent only) or 2 to 1000, got {}", o.path_steps));
  if (!std::isfinite(o.skin) || o.skin < 0.0)
    throw InputError("stiffness.skin", fmt::format("must be >= 0 m, got {}", o.skin));
}

namespace {

void check_options(const Specimen& s, const StiffnessOptions& o) {
  check_stiffness_options(o);
  if (s.material.wall_friction != 0.0)
    throw RunError(fmt::format("stiffness: the probe's walls are frictionless, but this specimen "
                               "has wall friction {}",
                               s.material.wall_friction));
}

nlohmann::json to_json_mpa(const std::array<Vec3, 3>& columns) {
  Mat3 m;
  for (int j = 0; j < 3; ++j)
    m.col(j) = columns[j] / 1e6;
  return io::to_json(m);
}

} // namespace

nlohmann::json stiffness_report(const Specimen& specimen, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_options(specimen, options);
  const double mu = specimen.material.friction;
  const Network net = build_network(specimen, options.skin);
  const Boundary box = boundary(specimen, net);
  Solver solver(net, specimen.material, specimen.rotation_locked,
                options.single_precision_nonzeros);
  const double strain = options.strain;
  // The no-slip tangents are shared by every load case: all their columns first, while their
  // factor is the current one.
  solver.no_slip();

  nlohmann::json report;
  // The tangents share the solver; the followed paths (jobs) are independent and run after.
  struct PathJob {
    int axis;
    bool prestress;
    PathAnswer answer;
  };
  std::vector<PathJob> jobs;
  std::map<int, Moduli> tangent, prestress_tangent;
  for (int axis : options.axes) {
    const LoadCase load{axis, true};
    Vec6 w;
    Eigen::VectorXd x;
    const LoadAnswer p = solve_load(solver, net, box, load, strain, false, {}, mu, &w, &x);
    const Moduli m = moduli(p.answer, axis), m0 = moduli(p.no_slip, axis);
    tangent[axis] = m;
    nlohmann::json j = {{"G0_MPa", m.g0 / 1e6},
                        {"nu0", m.nu0},
                        {"G0_tangent_MPa", m.g0 / 1e6},
                        {"nu0_tangent", m.nu0},
                        {"G0_no_slip_MPa", m0.g0 / 1e6},
                        {"nu0_no_slip", m0.nu0},
                        {"sliding_contacts", p.sliding.size()},
                        {"slip_iterations", p.iterations},
                        {"slip_converged", p.converged},
                        {"floppy_modes", p.floppy}};
    // The path matters only if the tangent's own answer carries contacts to the Coulomb limit
    // (otherwise the tangent is exact up to the Hertz curvature, ~1e-4).
    const int reaching = contacts_reaching_limit(net, w, x, specimen.material);
    j["contacts_reaching_limit"] = reaching;
    // The path carries the geometric stiffness of the contact forces, as the dynamic probe does:
    // without it the path of the loose specimens came out 1.6-4 % stiffer than the probe of the
    // same state, with it within 0.7 % (docs/modelling.md). On the tangent it changes dense
    // specimens by < 0.1 % and costs GMRES iterations on top of the Cholesky factor, so there it
    // is added only with --prestress (which also follows the plain path, for the comparison).
    const bool follow = options.path_steps > 0 && reaching > path_threshold * net.pair_contacts;
    if (follow) {
      jobs.push_back({axis, true, {}});
      if (options.prestress)
        jobs.push_back({axis, false, {}});
    }
    // The elastic answer: every contact sticking (no Coulomb limit), with the geometric stiffness
    // wherever the answer has it (the followed path), so that G0_elastic / G0 - 1 is what the
    // contacts at the limit take away and nothing else.
    Moduli elastic = m0;
    if (follow) {
      const CaseSolution e = solver.solve_case(SlipSet{}, true, load, strain, box);
      elastic = moduli(increments(e.walls, e.forces, true, box), axis);
    }
    j["G0_elastic_MPa"] = elastic.g0 / 1e6;
    j["nu0_elastic"] = elastic.nu0;
    j["elastic_prestress"] = follow;
    if (options.prestress) {
      const LoadAnswer g = solve_load(solver, net, box, load, strain, true, p.sliding, mu);
      const Moduli mg = moduli(g.answer, axis), mg0 = moduli(g.no_slip, axis);
      prestress_tangent[axis] = mg;
      j["G0_prestress_tangent_MPa"] = mg.g0 / 1e6;
      j["nu0_prestress_tangent"] = mg.nu0;
      j["prestress_change_tangent"] = mg.g0 / m.g0 - 1.0;
      j["G0_prestress_no_slip_MPa"] = mg0.g0 / 1e6;
      j["sliding_contacts_prestress"] = g.sliding.size();
    }
    report[axis_name(axis)] = j;
  }

  // With more than one thread every path gets a thread of its own, even beyond the cores, each
  // with a one-thread BLAS: the paths never synchronise, so the system shares the cores among
  // them, and none is left to finish alone on one core (its preconditioner solves are serial).
  // Three paths on two cores: 9.5 s instead of 10.5-10.9 s with two in parallel and the third
  // after them on both cores' BLAS. One thread (a study worker): one path after another.
  const int threads = thread_count();
  const bool parallel_paths = threads > 1 && jobs.size() > 1;
  if (parallel_paths)
    set_blas_thread_count(1);
  std::vector<std::exception_ptr> failed(jobs.size());
  const int path_threads = static_cast<int>(jobs.size());
#pragma omp parallel for schedule(static, 1) num_threads(path_threads) if (parallel_paths)
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    try {
      jobs[i].answer = follow_probe(net, box, jobs[i].axis, strain, options.path_steps,
                                    specimen.material, specimen.rotation_locked, jobs[i].prestress,
                                    options.single_precision_nonzeros);
    } catch (...) {
      failed[i] = std::current_exception();
    }
  }
  if (parallel_paths)
    set_blas_thread_count(threads);
  for (const std::exception_ptr& e : failed)
    if (e)
      std::rethrow_exception(e);

  for (const PathJob& job : jobs) {
    nlohmann::json& j = report[axis_name(job.axis)];
    const PathAnswer& path = job.answer;
    if (!job.prestress) {
      // With and without the geometric stiffness, on the path.
      j["G0_path_no_prestress_MPa"] = path.fit.g0 / 1e6;
      j["nu0_path_no_prestress"] = path.fit.nu0;
      continue;
    }
    j.update(io::to_json(path.fit));
    j["path_increments"] = path.increments;
    j["path_max_sliding_contacts"] = path.max_sliding;
    j["path_converged"] = path.converged;
    if (!path.converged)
      j["path_unconverged_change"] = path.unconverged_change;
    j["path_factorizations"] = path.factorizations;
    j["path_gmres_iterations"] = path.gmres_iterations;
    j["path_lu_factorizations"] = path.lu_factorizations;
  }
  if (options.prestress)
    for (int axis : options.axes) {
      // With and without the geometric stiffness: the paths where followed, else the tangents.
      nlohmann::json& j = report[axis_name(axis)];
      if (j.contains("path_increments")) {
        j["G0_prestress_MPa"] = j["G0_MPa"];
        j["nu0_prestress"] = j["nu0"];
        j["prestress_change"] =
            j["G0_MPa"].get<double>() / j["G0_path_no_prestress_MPa"].get<double>() - 1.0;
      } else {
        j["G0_prestress_MPa"] = prestress_tangent[axis].g0 / 1e6;
        j["nu0_prestress"] = prestress_tangent[axis].nu0;
        j["prestress_change"] = prestress_tangent[axis].g0 / tangent[axis].g0 - 1.0;
      }
    }
  if (!options.axes.empty()) {
    const nlohmann::json& first = report[axis_name(options.axes.front())];
    report["axis"] = axis_name(options.axes.front());
    for (const char* key : {"G0_MPa", "nu0", "G0_elastic_MPa", "nu0_elastic", "G0_prestress_MPa",
                            "nu0_prestress", "prestress_change"})
      if (first.contains(key))
        report[key] = first[key];
  }

  std::array<Vec3, 3> normal, normal_no_slip, normal_prestress;
  std::array<std::size_t, 3> normal_sliding{};
  for (int j = 0; j < 3; ++j) {
    const LoadAnswer p = solve_load(solver, net, box, {j, false}, strain, false, {}, mu);
    normal[j] = p.answer.stress / p.answer.strain[j];
    normal_no_slip[j] = p.no_slip.stress / p.no_slip.strain[j];
    normal_sliding[j] = p.sliding.size();
    if (options.prestress) {
      const LoadAnswer g = solve_load(solver, net, box, {j, false}, strain, true, p.sliding, mu);
      normal_prestress[j] = g.answer.stress / g.answer.strain[j];
    }
  }
  report["normal_stiffness_MPa"] = to_json_mpa(normal);
  report["normal_stiffness_no_slip_MPa"] = to_json_mpa(normal_no_slip);
  report["normal_stiffness_sliding_contacts"] = normal_sliding;
  report["normal_stiffness_definition"] =
      "d_sigma_i/d_eps_j; column j: uniaxial strain along j, the other four walls fixed";
  if (options.prestress)
    report["normal_stiffness_prestress_MPa"] = to_json_mpa(normal_prestress);

  report["strain"] = strain;
  report["path_steps"] = options.path_steps;
  report["axes"] = options.axes;
  report["slip_converged"] = std::all_of(options.axes.begin(), options.axes.end(), [&](int a) {
    const nlohmann::json& j = report[axis_name(a)];
    return j["slip_converged"].get<bool>() && j.value("path_converged", true);
  });
  report["path_followed"] = std::any_of(options.axes.begin(), options.axes.end(), [&](int a) {
    return report[axis_name(a)].contains("path_increments");
  });
  report["prestress"] = options.prestress;
  report["path_prestress"] = true; // files without it come from a version whose path lacked it
  report["path_slip_within_step"] = true; // without: contacts slid from the next increment only
  report["rotation_locked"] = specimen.rotation_locked;
  report["contacts"] = net.pair_contacts;
  report["wall_contacts"] = net.contacts.size() - net.pair_contacts;
  report["contacts_at_limit"] = net.at_limit.size();
  report["rattlers_removed"] = net.rattlers;
  report["floppy_modes"] = solver.no_slip().floppy;
  report["dofs"] = net.dofs() + 6;
  report["nonzeros"] = net.pattern.nonZeros();
  report["factor_nonzeros"] = solver.factor_nonzeros();
  report["factorizations"] = solver.factorizations();
  report["solve_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string stiffness_state(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "probe_start") ? "probe_start" : "specimen";
}

nlohmann::json stiffness_of_directory(const std::filesystem::path& dir,
                                      const StiffnessOptions& options) {
  const std::string state = stiffness_state(dir);
  const Specimen specimen = io::load_specimen(dir / state);
  nlohmann::json report = stiffness_report(specimen, options);
  report["state"] = state;
  io::write_json(report, dir / "stiffness.json");
  return report;
}

std::vector<std::string> stiffness_warnings(const nlohmann::json& report) {
  std::vector<std::string> out;
  for (int axis : report.at("axes").get<std::vector<int>>()) {
    const auto& j = report[axis_name(axis)];
    if (!j["slip_converged"].get<bool>())
      out.push_back(fmt::format("the sliding set of the {} tangent alternates between two sets "
                                "without settling; its G0_tangent_MPa is that of the last one",
                                axis_name(axis)));
    if (!j.value("path_converged", true))
      out.push_back(fmt::format(
          "along {}, the sliding set of a path increment did not settle in {} iterations (its "
          "stress and strain increments still changed by {:.1e} between iterations; settled is "
          "below {:.0e}): G0 {:.2f} MPa carries that uncertainty",
          axis_name(axis), max_slip_iterations, j["path_unconverged_change"].get<double>(),
          answer_tolerance, j["G0_MPa"].get<double>()));
  }
  return out;
}

StepLaw crossing_step_law(const Eigen::Vector3d& normal, double kn, double kt, double fn,
                          const Eigen::Vector3d& shear, double mu, const Eigen::Vector3d& d) {
  Contact c;
  c.normal = normal;
  c.kn = kn;
  c.kt = kt;
  c.fn = fn;
  c.shear = shear;
  StepLaw out;
  Mat3 law = sticking_law(c), change = Mat3::Zero();
  if (const std::optional<Crossing> x = crossing(c, d, mu)) {
    Mat3 sym, nonsym;
    sliding_change(c, x->fraction, x->direction, mu, sym, nonsym);
    law += sym + nonsym;
    change = x->change;
    out.crosses = true;
    out.sliding_fraction = x->fraction;
    out.direction = x->direction;
  }
  out.force = -law * d;
  out.derivative = -(law + change);
  return out;
}

Eigen::SparseMatrix<double> contact_tangent(const Specimen& specimen, double skin, bool prestress) {
  const int walls = 6 * static_cast<int>(specimen.clumps.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (const Contact& c : gather_contacts(specimen, skin)) {
    std::vector<int> dof;
    for (int i = 0; i < 6; ++i)
      dof.push_back(6 * c.clump1 + i);
    Eigen::MatrixXd k;
    if (c.wall >= 0) {
      const WallBlocks b = wall_blocks(c, 1.0, prestress);
      k = b.sym + b.nonsym;
      dof.push_back(walls + c.wall);
    } else {
      k = pair_sticking(c, 1.0, 1.0);
      if (prestress)
        k += pair_prestress(c, 1.0, 1.0);
      for (int i = 0; i < 6; ++i)
        dof.push_back(6 * c.clump2 + i);
    }
    for (int j = 0; j < k.cols(); ++j)
      for (int i = 0; i < k.rows(); ++i)
        entries.emplace_back(dof[i], dof[j], k(i, j));
  }
  Eigen::SparseMatrix<double> m(walls + 6, walls + 6);
  m.setFromTriplets(entries.begin(), entries.end());
  return m;
}

} // namespace g0lab::linear
