// The solver of one tangent: the no-slip response by direct solves, any other slip set or the
// geometric stiffness by bordered GMRES on the Cholesky factor (LU as the fallback), and the
// Newton steps of a path increment.
#pragma once

#include "g0lab/linear/load_cases.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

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
    geometric_boundary_.reset();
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
      const BoundaryNonsym extra = boundary_extra(prestress);
      Bordered system = bordered(sliding, prestress, extra, c, b);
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
        add_crossing_changes(sliding, c, b, system);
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
        if (net_.periodic)
          out.forces += extra.walls * out.walls + extra.forces * out.particles;
        out.floppy = floppy_;
        return out;
      }
      factorize(sliding);
    }
  }

  // The boundary block of the sticking law with the particles held: the walls' own stiffness, or
  // a periodic cell's affine K_ee.
  const Mat6& unrelaxed_boundary() { return sticking().walls; }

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

  Bordered bordered(const SlipSet& sliding, bool prestress, const BoundaryNonsym& extra,
                    const WallConditions& c, const Boundary& b) {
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
    if (net_.periodic) {
      add_boundary(extra, c, b, s);
      s.rhs.head(n) -= extra.coupling * c.prescribed;
      for (int i = 0; i < m; ++i)
        s.rhs[n + i] -= b.inward[c.free[i]] * extra.walls.row(c.free[i]).dot(c.prescribed);
    }
    return s;
  }

  // A periodic cell's non-symmetric boundary parts of the current slip set's tangent (after
  // assemble): the sliding contacts', and with `prestress` the geometric stiffness's, fixed DOFs
  // cleared. Zero-sized between walls.
  BoundaryNonsym boundary_extra(bool prestress) {
    BoundaryNonsym out = boundary_nonsym_;
    if (!net_.periodic || !prestress)
      return out;
    if (!geometric_boundary_)
      geometric_boundary_ = assemble_geometric_boundary(net_);
    out.coupling += geometric_boundary_->coupling;
    out.forces += geometric_boundary_->forces;
    out.walls += geometric_boundary_->walls;
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d]) {
        out.coupling.row(d).setZero();
        out.forces.col(d).setZero();
      }
    return out;
  }

  // Adds a periodic cell's non-symmetric boundary parts x to the matrices of s.
  static void add_boundary(const BoundaryNonsym& x, const WallConditions& c, const Boundary& b,
                           Bordered& s) {
    const int m = static_cast<int>(c.free.size());
    for (int i = 0; i < m; ++i) {
      const int w = c.free[i];
      s.free_coupling.col(i) += x.coupling.col(w);
      s.d.row(i) += b.inward[w] * x.forces.row(w);
      for (int j = 0; j < m; ++j)
        s.e(i, j) += b.inward[w] * x.walls(w, c.free[j]);
    }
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

  // Adds E of solve_case's Newton step to the bordered system s of load conditions c: to its
  // particle tangent and, in a periodic cell, to its free strains' rows and columns.
  void add_crossing_changes(const SlipSet& sliding, const WallConditions& conditions,
                            const Boundary& b, Bordered& s) const {
    Sparse e = net_.pattern;
    BoundaryNonsym boundary = zero_boundary();
    for (std::size_t i = 0; i < sliding.size(); ++i) {
      const int contact = sliding.contacts[i];
      const Contact& c = net_.contacts[contact];
      const Mat3x12 map =
          pair_map(c, net_.length[net_.kept[c.clump1]], net_.length[net_.kept[c.clump2]]);
      scatter(net_, contact, Mat12(map.transpose() * sliding.change[i] * map), e);
      if (net_.periodic)
        add_pair_boundary(net_, c, sliding.change[i], boundary.coupling, &boundary.forces,
                          boundary.walls);
    }
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d])
        constrain(e, d, 0.0);
    add_values(s.k, e);
    if (!net_.periodic)
      return;
    for (int d = 0; d < net_.dofs(); ++d)
      if (fixed_[d]) {
        boundary.coupling.row(d).setZero();
        boundary.forces.col(d).setZero();
      }
    add_boundary(boundary, conditions, b, s);
  }

  BoundaryNonsym zero_boundary() const {
    const int n = net_.periodic ? net_.dofs() : 0;
    return {Eigen::MatrixXd::Zero(n, 6), Eigen::MatrixXd::Zero(6, n), Mat6::Zero()};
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
    boundary_nonsym_ = zero_boundary();
    add_sliding(net_, sliding, mu_, &assembly_, nullptr, &boundary_nonsym_);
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
    if (net_.periodic) {
      boundary_nonsym_.coupling.row(d).setZero();
      boundary_nonsym_.forces.col(d).setZero();
    }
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
  BoundaryNonsym boundary_nonsym_; // periodic cell: the sliding contacts' non-symmetric part
  double diagonal_ = 0.0;          // of the fixed DOFs in assembly_.sym
  bool assembled_ = false;
  SlipSet assembled_slip_;
  std::vector<char> fixed_;
  int floppy_ = 0;
  std::optional<Response> no_slip_;
  std::optional<Assembly> sticking_;
  std::optional<Sparse> geometric_;
  std::optional<BoundaryNonsym> geometric_boundary_; // periodic: assemble_geometric_boundary
  std::map<LoadCase, Eigen::VectorXd> guesses_;      // the last solution of each load case
  int gmres_iterations_ = 0, lu_factorizations_ = 0;
};

// Relative displacement d of a contact's point (body 1 minus body 2, or minus the wall) for the
// scaled particle displacements x and the boundary DOFs w (the walls' displacements, or a periodic
// cell's strain); the contact law acts on it.
Vec3 contact_displacement(const Network& net, const Contact& c, const Eigen::VectorXd& x,
                          const Vec6& w) {
  const int p = net.kept[c.clump1];
  Vec3 d = point_map(c.arm1, net.length[p]) * x.segment<6>(6 * p);
  if (c.wall >= 0)
    return d - w[c.wall] * Vec3::Unit(c.wall / 2);
  const int q = net.kept[c.clump2];
  d -= point_map(c.arm2, net.length[q]) * x.segment<6>(6 * q);
  if (net.periodic)
    d += strain_map(c) * w;
  return d;
}

} // namespace
} // namespace g0lab::linear
