// Assembly of the network's tangent (sticking law, geometric stiffness, sliding contacts) into
// sparse matrices, and the floppy modes of each clump's own block.
#pragma once

#include "g0lab/linear/contact_network.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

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

// The symmetric part of a tangent (factorised): particle matrix, particle-boundary coupling and
// the boundary block (symmetric for walls, which see only kn; in a periodic cell the sliding
// contacts' non-symmetric part goes to BoundaryNonsym).
struct Assembly {
  Sparse sym;
  Eigen::MatrixXd coupling; // dofs x 6
  Mat6 walls = Mat6::Zero();
};

// A pair contact's 3x3 law L on its boundary DOFs in a periodic cell (d = B q + E e): B^T L E
// into the particle rows of the coupling, E^T L B into the boundary rows (the transpose of the
// former where L is symmetric) and E^T L E into the boundary block.
struct BoundaryNonsym {
  Eigen::MatrixXd coupling; // dofs x 6: particle rows
  Eigen::MatrixXd forces;   // 6 x dofs: boundary rows
  Mat6 walls = Mat6::Zero();
};

void add_pair_boundary(const Network& net, const Contact& c, const Mat3& law,
                       Eigen::MatrixXd& coupling, Eigen::MatrixXd* forces, Mat6& walls) {
  const int p = net.kept[c.clump1], q = net.kept[c.clump2];
  const Mat3x12 b = pair_map(c, net.length[p], net.length[q]);
  const Mat36 e = strain_map(c);
  const Eigen::Matrix<double, 12, 6> particle_rows = b.transpose() * law * e;
  coupling.middleRows<6>(6 * p) += particle_rows.topRows<6>();
  coupling.middleRows<6>(6 * q) += particle_rows.bottomRows<6>();
  if (forces) {
    const Eigen::Matrix<double, 6, 12> boundary_rows = e.transpose() * law * b;
    forces->middleCols<6>(6 * p) += boundary_rows.leftCols<6>();
    forces->middleCols<6>(6 * q) += boundary_rows.rightCols<6>();
  }
  walls += e.transpose() * law * e;
}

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
    if (net.periodic)
      add_pair_boundary(net, c, sticking_law(c), a.coupling, nullptr, a.walls);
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

// A periodic cell's geometric stiffness on its strain: the pairs' particle rows against the
// strain, the strain's rows (the virial's geometric increment, pair_geometric_strain_rows)
// against the particles and the strain, on the scaled DOFs. Zero-sized between walls.
BoundaryNonsym assemble_geometric_boundary(const Network& net) {
  const int n = net.periodic ? net.dofs() : 0;
  BoundaryNonsym g{Eigen::MatrixXd::Zero(n, 6), Eigen::MatrixXd::Zero(6, n), Mat6::Zero()};
  if (!net.periodic)
    return g;
  for (const Contact& c : net.contacts) {
    const int p = net.kept[c.clump1], q = net.kept[c.clump2];
    const Eigen::Matrix<double, 12, 6> particle_rows = pair_geometric_strain(c);
    const StrainRows strain_rows = pair_geometric_strain_rows(c, pair_geometric(c), particle_rows);
    const double lp = net.length[p], lq = net.length[q];
    for (const auto& [clump, offset, length] : {std::tuple{p, 0, lp}, std::tuple{q, 6, lq}}) {
      Eigen::Matrix<double, 6, 6> rows = particle_rows.middleRows<6>(offset);
      rows.bottomRows<3>() /= length; // the rotation rows act on l theta
      g.coupling.middleRows<6>(6 * clump) += rows;
      Eigen::Matrix<double, 6, 6> cols = strain_rows.particles.middleCols<6>(offset);
      cols.rightCols<3>() /= length;
      g.forces.middleCols<6>(6 * clump) += cols;
    }
    g.walls += strain_rows.strain;
  }
  return g;
}

// Adds what the sliding contacts change: the symmetric part into sym (with its boundary coupling
// in a periodic cell), the non-symmetric coupling into nonsym's particle matrix and, in a
// periodic cell, into nonsym_boundary.
void add_sliding(const Network& net, const SlipSet& sliding, double mu, Assembly* sym,
                 Sparse* nonsym, BoundaryNonsym* nonsym_boundary = nullptr) {
  for (std::size_t i = 0; i < sliding.size(); ++i) {
    const int k = sliding.contacts[i];
    const Contact& c = net.contacts[k];
    const PairBlocks b =
        pair_sliding(c, net.length[net.kept[c.clump1]], net.length[net.kept[c.clump2]],
                     sliding.fraction[i], sliding.direction[i], mu);
    if (sym)
      scatter(net, k, b.sym, sym->sym);
    if (nonsym)
      scatter(net, k, b.nonsym, *nonsym);
    if (!net.periodic)
      continue;
    Mat3 law_sym, law_nonsym;
    sliding_change(c, sliding.fraction[i], sliding.direction[i], mu, law_sym, law_nonsym);
    if (sym)
      add_pair_boundary(net, c, law_sym, sym->coupling, nullptr, sym->walls);
    if (nonsym_boundary)
      add_pair_boundary(net, c, law_nonsym, nonsym_boundary->coupling, &nonsym_boundary->forces,
                        nonsym_boundary->walls);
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

} // namespace
} // namespace g0lab::linear
