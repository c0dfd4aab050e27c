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

#include "g0lab/linear/probe_path.hpp"

namespace g0lab::linear {

namespace {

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

// One probe axis's path to follow, with or without the geometric stiffness.
struct PathJob {
  int axis;
  bool prestress;
  PathAnswer answer;
};

// The tangent's answers of the triaxial probes, axis by axis ("x", "y", "z" of the report), the
// paths they call for, and the moduli the prestress comparison needs.
struct TangentAnswers {
  nlohmann::json report;
  std::vector<PathJob> jobs;
  std::map<int, Moduli> tangent, prestress_tangent;
};

TangentAnswers probe_tangents(Solver& solver, const Network& net, const Boundary& box,
                              const Specimen& specimen, const StiffnessOptions& options) {
  const double mu = specimen.material.friction, strain = options.strain;
  TangentAnswers out;
  nlohmann::json& report = out.report;
  std::vector<PathJob>& jobs = out.jobs;
  std::map<int, Moduli>&tangent = out.tangent, &prestress_tangent = out.prestress_tangent;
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
}

// The followed paths' answers into their axes, and with prestress the change it makes.
void add_paths(nlohmann::json& report, const TangentAnswers& answers,
               const StiffnessOptions& options) {
  const auto& tangent = answers.tangent;
  const auto& prestress_tangent = answers.prestress_tangent;
  for (const PathJob& job : answers.jobs) {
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
        j["G0_prestress_MPa"] = prestress_tangent.at(axis).g0 / 1e6;
        j["nu0_prestress"] = prestress_tangent.at(axis).nu0;
        j["prestress_change"] = prestress_tangent.at(axis).g0 / tangent.at(axis).g0 - 1.0;
      }
    }
}

// The normal-stiffness block: uniaxial strain along each axis with the other four walls fixed.
void add_normal_stiffness(nlohmann::json& report, Solver& solver, const Network& net,
                          const Boundary& box, const Specimen& specimen,
                          const StiffnessOptions& options) {
  const double mu = specimen.material.friction, strain = options.strain;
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
}

} // namespace

nlohmann::json stiffness_report(const Specimen& specimen, const StiffnessOptions& options) {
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
  follow_paths(answers.jobs, net, box, specimen, options);
  nlohmann::json report = std::move(answers.report);
  add_paths(report, answers, options);
  if (!options.axes.empty()) {
    const nlohmann::json& first = report[axis_name(options.axes.front())];
    report["axis"] = axis_name(options.axes.front());
    for (const char* key : {"G0_MPa", "nu0", "G0_elastic_MPa", "nu0_elastic", "G0_prestress_MPa",
                            "nu0_prestress", "prestress_change"})
      if (first.contains(key))
        report[key] = first[key];
  }

  add_normal_stiffness(report, solver, net, box, specimen, options);

  report["strain"] = options.strain;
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
