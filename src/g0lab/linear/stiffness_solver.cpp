#include "g0lab/linear/stiffness_solver.hpp"

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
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
#include <optional>
#include <tuple>

#include "g0lab/linear/probe_path.hpp"

namespace g0lab::linear {

namespace {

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

bool StiffnessReport::slip_converged() const {
  return std::all_of(axes.begin(), axes.end(),
                     [](const AxisStiffness& a) { return a.converged(); });
}

bool StiffnessReport::path_followed() const {
  return std::any_of(axes.begin(), axes.end(),
                     [](const AxisStiffness& a) { return a.path.has_value(); });
}

namespace {

void check_options(const Specimen& s, const StiffnessOptions& o) {
  check_stiffness_options(o);
  if (s.cell)
    return;
  if (s.material.wall_friction != 0.0)
    throw RunError(fmt::format("stiffness: the probe's walls are frictionless, but this specimen "
                               "has wall friction {}",
                               s.material.wall_friction));
}

// One probe axis's path to follow, with or without the geometric stiffness: the answer, or the
// path without it that --prestress compares the answer with.
struct PathJob {
  LoadCase load;
  std::size_t slot; // index into the report's axes (triaxial), or the tensor's column
  bool prestress;
  bool comparison;
  FollowedPath answer;
};

// The tangent's answers of the triaxial probes, axis by axis, and the paths they call for.
struct TangentAnswers {
  std::vector<AxisStiffness> axes;
  std::vector<PathJob> jobs;
};

TangentAnswers probe_tangents(Solver& solver, const Network& net, const Boundary& box,
                              const Specimen& specimen, const StiffnessOptions& options) {
  const double mu = specimen.material.friction, strain = options.strain;
  TangentAnswers out;
  for (int axis : options.axes) {
    const LoadCase load{axis, true};
    Vec6 w;
    Eigen::VectorXd x;
    const LoadAnswer p = solve_load(solver, net, box, load, strain, false, {}, mu, &w, &x);
    AxisStiffness a;
    a.axis = axis;
    a.tangent = moduli(p.answer, axis);
    a.no_slip = moduli(p.no_slip, axis);
    a.sliding_contacts = p.sliding.size();
    a.slip_iterations = p.iterations;
    a.slip_converged = p.converged;
    a.floppy_modes = p.floppy;
    // The path matters only if the tangent's own answer carries contacts to the Coulomb limit
    // (otherwise the tangent is exact up to the Hertz curvature, ~1e-4).
    a.contacts_reaching_limit = contacts_reaching_limit(net, w, x, specimen.material);
    // The path carries the geometric stiffness of the contact forces, as the dynamic probe does:
    // without it the path of the loose specimens came out 1.6-4 % stiffer than the probe of the
    // same state, with it within 0.7 % (docs/modelling.md). On the tangent it changes dense
    // specimens by < 0.1 % and costs GMRES iterations on top of the Cholesky factor, so there it
    // is added only with --prestress (which also follows the plain path, for the comparison).
    const bool follow =
        options.path_steps > 0 && a.contacts_reaching_limit > path_threshold * net.pair_contacts;
    if (follow) {
      out.jobs.push_back({load, out.axes.size(), true, false, {}});
      if (options.prestress)
        out.jobs.push_back({load, out.axes.size(), false, true, {}});
    }
    // The elastic answer: every contact sticking (no Coulomb limit), with the geometric stiffness
    // wherever the answer has it (the followed path), so that G0_elastic / G0 - 1 is what the
    // contacts at the limit take away and nothing else.
    a.elastic = a.no_slip;
    if (follow) {
      const CaseSolution e = solver.solve_case(SlipSet{}, true, load, strain, box);
      a.elastic = moduli(increments(e.walls, e.forces, true, box), axis);
    }
    a.elastic_prestress = follow;
    if (options.prestress) {
      const LoadAnswer g = solve_load(solver, net, box, load, strain, true, p.sliding, mu);
      const Moduli mg = moduli(g.answer, axis);
      a.prestress_tangent = PrestressTangent{mg, moduli(g.no_slip, axis).g0, g.sliding.size(),
                                             mg.g0 / a.tangent.g0 - 1.0};
    }
    out.axes.push_back(a);
  }
  return out;
}

// Follows the paths of `jobs` (each on a solver of its own).
void follow_paths(std::vector<PathJob>& jobs, const Network& net, const Boundary& box,
                  const Specimen& specimen, const StiffnessOptions& options) {
  const double strain = options.strain;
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
      jobs[i].answer = follow_probe(net, box, jobs[i].load, strain, options.path_steps,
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
}

// The followed paths into their axes, and with prestress the change the geometric stiffness
// makes: on the path where it was followed (the ratio of the moduli in MPa), else on the tangent.
void add_paths(std::vector<AxisStiffness>& axes, const std::vector<PathJob>& jobs,
               const StiffnessOptions& options) {
  for (const PathJob& job : jobs) {
    if (!job.load.triaxial)
      continue;
    AxisStiffness& a = axes[job.slot];
    if (!job.comparison)
      a.path = job.answer;
    else
      a.path_no_prestress = Moduli{job.answer.fit.g0, job.answer.fit.nu0};
  }
  if (options.prestress)
    for (AxisStiffness& a : axes) {
      if (a.path) {
        a.prestress = a.answer();
        a.prestress_change = (a.path->fit.g0 / 1e6) / (a.path_no_prestress->g0 / 1e6) - 1.0;
      } else {
        a.prestress = a.prestress_tangent->answer;
        a.prestress_change = a.prestress_tangent->change;
      }
    }
}

// A periodic cell's tensor on the solver of its network: the no-slip response to the six strains
// (the condensed K_ee - K_eu K_uu^-1 K_ue over the volume), the sticking one without relaxation
// (K_ee / V) and each strain's tangent with the sliding set iterated; the columns whose tangent
// carries contacts to the Coulomb limit go to `jobs`, to be followed (add_column_paths).
CellTensor solve_tensor(Solver& solver, const Network& net, const Boundary& box,
                        const Specimen& specimen, const StiffnessOptions& options,
                        std::vector<PathJob>& jobs) {
  CellTensor t;
  const Response& r = solver.no_slip();
  t.relaxed = 0.5 * (r.walls + r.walls.transpose()) / box.volume;
  t.affine = solver.unrelaxed_boundary() / box.volume;
  for (int j = 0; j < 6; ++j) {
    const LoadCase load{j, false};
    Vec6 w;
    Eigen::VectorXd x;
    const LoadAnswer p = iterate_slip(solver, net, box, load, options.strain, false, {},
                                      specimen.material.friction, false, &w, &x);
    t.coulomb.col(j) = p.forces / (box.volume * p.walls[j]);
    t.sliding_contacts[j] = p.sliding.size();
    t.slip_converged = t.slip_converged && p.converged;
    t.contacts_reaching_limit[j] = contacts_reaching_limit(net, w, x, specimen.material);
    if (options.path_steps > 0 && t.contacts_reaching_limit[j] > path_threshold * net.pair_contacts)
      jobs.push_back({load, static_cast<std::size_t>(j), false, false, {}});
  }
  t.contacts = net.pair_contacts;
  t.contacts_at_limit = net.at_limit.size();
  t.rattlers_removed = net.rattlers;
  t.floppy_modes = r.floppy;
  t.dofs = net.dofs();
  return t;
}

// The followed columns of `jobs` into the tensor: each the secant of its path.
void add_column_paths(CellTensor& t, const std::vector<PathJob>& jobs, const Boundary& box) {
  for (const PathJob& job : jobs) {
    if (job.load.triaxial)
      continue;
    const FollowedPath& p = job.answer;
    t.coulomb.col(job.slot) = p.boundary_forces / (box.volume * p.boundary[job.slot]);
    t.followed[job.slot] = true;
    t.slip_converged = t.slip_converged && p.converged;
  }
}

// The normal-stiffness block: uniaxial strain along each axis with the other four walls fixed.
void add_normal_stiffness(StiffnessReport& report, Solver& solver, const Network& net,
                          const Boundary& box, const Specimen& specimen,
                          const StiffnessOptions& options) {
  const double mu = specimen.material.friction, strain = options.strain;
  for (int j = 0; j < 3; ++j) {
    const LoadAnswer p = solve_load(solver, net, box, {j, false}, strain, false, {}, mu);
    report.normal[j] = p.answer.stress / p.answer.strain[j];
    report.normal_no_slip[j] = p.no_slip.stress / p.no_slip.strain[j];
    report.normal_sliding[j] = p.sliding.size();
    if (options.prestress) {
      const LoadAnswer g = solve_load(solver, net, box, {j, false}, strain, true, p.sliding, mu);
      report.normal_prestress[j] = g.answer.stress / g.answer.strain[j];
    }
  }
}

} // namespace

CellTensor cell_tensor(const Specimen& specimen, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!specimen.cell)
    throw RunError("stiffness: the tensor of the cell's six strains needs a periodic specimen");
  check_options(specimen, options);
  const Network net = build_network(specimen, options.skin);
  Solver solver(net, specimen.material, specimen.rotation_locked,
                options.single_precision_nonzeros);
  const Boundary box = boundary(specimen, net);
  std::vector<PathJob> jobs;
  CellTensor t = solve_tensor(solver, net, box, specimen, options, jobs);
  follow_paths(jobs, net, box, specimen, options);
  add_column_paths(t, jobs, box);
  t.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return t;
}

EngineeringConstants engineering_constants(const Eigen::Matrix<double, 6, 6>& c) {
  const Mat6 s = c.inverse();
  EngineeringConstants e;
  for (int i = 0; i < 3; ++i) {
    e.young[i] = 1.0 / s(i, i);
    e.shear[i] = 1.0 / s(i + 3, i + 3);
    for (int j = 0; j < 3; ++j)
      e.poisson(i, j) = i == j ? 0.0 : -s(i, j) / s(i, i);
    // The probe along i: d_sigma_i alone, gamma = eps_i - (eps_j + eps_k) / 2.
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    e.triaxial_g0[i] = 1.0 / (2.0 * (s(i, i) - 0.5 * (s(j, i) + s(k, i))));
    e.triaxial_nu0[i] = -(s(j, i) + s(k, i)) / (2.0 * s(i, i));
  }
  const double c11 = (c(0, 0) + c(1, 1) + c(2, 2)) / 3.0, c12 = (c(0, 1) + c(1, 2) + c(0, 2)) / 3.0;
  const double c44 = (c(3, 3) + c(4, 4) + c(5, 5)) / 3.0;
  e.zener = 2.0 * c44 / (c11 - c12);
  return e;
}

StiffnessReport stiffness_report(const Specimen& specimen, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_options(specimen, options);
  const Network net = build_network(specimen, options.skin);
  const Boundary box = boundary(specimen, net);
  Solver solver(net, specimen.material, specimen.rotation_locked,
                options.single_precision_nonzeros);
  // The no-slip tangents are shared by every load case: all their columns first, while their
  // factor is the current one.
  solver.no_slip();
  // The tangents share the solver; the followed paths (jobs) are independent and run after.
  TangentAnswers answers = probe_tangents(solver, net, box, specimen, options);
  StiffnessReport report;
  report.options = options;
  std::optional<CellTensor> tensor;
  if (box.periodic) {
    tensor = solve_tensor(solver, net, box, specimen, options, answers.jobs);
    // The cell's uniaxial strains are its tensor's normal columns, before any is followed.
    for (int j = 0; j < 3; ++j) {
      report.normal[j] = tensor->coulomb.col(j).head<3>();
      report.normal_no_slip[j] = tensor->relaxed.col(j).head<3>();
      report.normal_sliding[j] = tensor->sliding_contacts[j];
    }
  }
  follow_paths(answers.jobs, net, box, specimen, options);
  add_paths(answers.axes, answers.jobs, options);
  if (tensor)
    add_column_paths(*tensor, answers.jobs, box);
  report.axes = std::move(answers.axes);
  if (!box.periodic || options.prestress)
    add_normal_stiffness(report, solver, net, box, specimen, options);
  report.tensor = std::move(tensor);
  report.rotation_locked = specimen.rotation_locked;
  report.free_shears = box.free_shears;
  report.contacts = net.pair_contacts;
  report.wall_contacts = net.contacts.size() - net.pair_contacts;
  report.contacts_at_limit = net.at_limit.size();
  report.rattlers_removed = net.rattlers;
  report.floppy_modes = solver.no_slip().floppy;
  report.dofs = net.dofs() + 6;
  report.nonzeros = net.pattern.nonZeros();
  report.factor_nonzeros = solver.factor_nonzeros();
  report.factorizations = solver.factorizations();
  report.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::vector<std::string> stiffness_warnings(const StiffnessReport& report) {
  std::vector<std::string> out;
  for (const AxisStiffness& a : report.axes) {
    if (!a.slip_converged)
      out.push_back(fmt::format("the sliding set of the {} tangent alternates between two sets "
                                "without settling; its G0_tangent_MPa is that of the last one",
                                axis_name(a.axis)));
    if (a.path && !a.path->converged)
      out.push_back(fmt::format(
          "along {}, the sliding set of a path increment did not settle in {} iterations (its "
          "stress and strain increments still changed by {:.1e} between iterations; settled is "
          "below {:.0e}): G0 {:.2f} MPa carries that uncertainty",
          axis_name(a.axis), max_slip_iterations, a.path->unconverged_change, answer_tolerance,
          a.answer().g0 / 1e6));
  }
  if (report.tensor && !report.tensor->slip_converged)
    out.push_back(fmt::format("the sliding set of a column of the cell's Coulomb tensor did not "
                              "settle (it alternates, or a followed increment kept changing); that "
                              "column is the last set's"));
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
    } else if (specimen.cell) { // the pair and the cell's strain
      Eigen::Matrix<double, 3, 18> map;
      map << pair_map(c, 1.0, 1.0), strain_map(c);
      k = map.transpose() * sticking_law(c) * map;
      if (prestress) {
        const Mat12 g = pair_geometric(c);
        const Eigen::Matrix<double, 12, 6> g_strain = pair_geometric_strain(c);
        const StrainRows rows = pair_geometric_strain_rows(c, g, g_strain);
        k.topLeftCorner<12, 12>() += g;
        k.topRightCorner<12, 6>() += g_strain;
        k.bottomLeftCorner<6, 12>() += rows.particles;
        k.bottomRightCorner<6, 6>() += rows.strain;
      }
      for (int i = 0; i < 6; ++i)
        dof.push_back(6 * c.clump2 + i);
      for (int i = 0; i < 6; ++i)
        dof.push_back(walls + i);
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
