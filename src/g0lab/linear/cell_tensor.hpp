// The stiffness tensor of a periodic specimen by linear response: the six strain components of the
// cell imposed one at a time, the clumps relaxed to equilibrium (every contact sticking), against
// the affine estimate in which the clumps follow the strain.
#pragma once

#include "g0lab/linear/cholesky_factor.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

// The affine part of a pair's relative contact displacement (body 1 minus body 2, as pair_map) for
// the strain in Voigt order (e_xx, e_yy, e_zz, g_yz, g_xz, g_xy; engineering shears): the cell's
// strain moves the centroid of clump 2's image by E l relative to clump 1's, l = arm1 - arm2 the
// branch between them, so the pair's d changes by -E l.
Mat36 affine_map(const Contact& c) {
  const Vec3 l = c.arm1 - c.arm2;
  Mat36 m;
  m << l[0], 0, 0, 0, 0.5 * l[2], 0.5 * l[1], //
      0, l[1], 0, 0.5 * l[2], 0, 0.5 * l[0],  //
      0, 0, l[2], 0.5 * l[1], 0.5 * l[0], 0;
  return -m;
}

CellTensor solve_cell_tensor(const Specimen& s, double skin) {
  const auto start = std::chrono::steady_clock::now();
  const Network net = build_network(s, skin);
  if (net.contacts.empty())
    throw RunError("stiffness: the periodic specimen has no load-bearing contacts");
  // The tangent as for walls, with the six strains in the walls' place: the particle block, the
  // particles' coupling to each strain and the strains' own block.
  Assembly a{net.pattern, Eigen::MatrixXd::Zero(net.dofs(), 6)};
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    const int p = net.kept[c.clump1], q = net.kept[c.clump2];
    const Mat3x12 b = pair_map(c, net.length[p], net.length[q]);
    const Mat3 law = sticking_law(c);
    const Mat36 e = affine_map(c);
    scatter(net, k, Mat12(b.transpose() * law * b), a.sym);
    const Eigen::Matrix<double, 12, 6> coupling = b.transpose() * law * e;
    a.coupling.middleRows<6>(6 * p) += coupling.topRows<6>();
    a.coupling.middleRows<6>(6 * q) += coupling.bottomRows<6>();
    a.walls += e.transpose() * law * e;
  }
  // Fixed DOFs: each clump's own floppy modes, the rotations of a rotation-locked specimen, and
  // what the pivots find (the periodic network's three rigid translations among them).
  const double diagonal = a.sym.diagonal().mean();
  std::vector<char> fixed(net.dofs(), 0);
  CellTensor t;
  const auto fix = [&](int d) {
    if (fixed[d])
      return;
    fixed[d] = 1;
    constrain(a.sym, d, diagonal);
    a.coupling.row(d).setZero();
    ++t.fixed_dofs;
  };
  const int free_per_clump = s.rotation_locked ? 3 : 6;
  for (int d : local_floppy(net, a.sym, free_per_clump))
    fix(d);
  if (s.rotation_locked)
    for (int d = 0; d < net.dofs(); ++d)
      if (d % 6 >= 3)
        fix(d);
  CholeskyFactor factor;
  bool detect = true;
  for (int round = 0;; ++round) {
    const std::vector<int> floppy = factor.factorize(a.sym, detect);
    if (floppy.empty())
      break;
    detect = floppy.size() > 1;
    if (round == max_floppy_rounds)
      throw RunError(fmt::format("stiffness: the periodic tangent is still singular after fixing "
                                 "{} DOFs in {} rounds",
                                 t.fixed_dofs, round + 1));
    for (int d : floppy)
      fix(d);
  }
  // Each strain's load on the particles, -K_ue e, relaxed: u = -K_uu^-1 K_ue, so that the
  // energy's Hessian in the strain is K_ee - K_eu K_uu^-1 K_ue.
  const Eigen::MatrixXd relaxed_coupling = factor.solve(a.coupling);
  const double volume = s.cell->volume();
  const Mat6 relaxed = a.walls - a.coupling.transpose() * relaxed_coupling;
  t.relaxed = 0.5 * (relaxed + relaxed.transpose()) / volume;
  t.affine = a.walls / volume;
  t.contacts = net.contacts.size();
  t.rattlers_removed = static_cast<int>(s.clumps.size()) - net.clumps();
  t.dofs = net.dofs();
  t.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return t;
}

} // namespace
} // namespace g0lab::linear
