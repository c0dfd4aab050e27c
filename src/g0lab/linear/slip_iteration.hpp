// The Coulomb slip iteration: which contacts reach the limit under a solution, where within the
// step they cross it, and the fixed point of the sliding set of a load case.
#pragma once

#include "g0lab/linear/tangent_solver.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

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

// The slip set that the step (x, w) implies. A contact at the limit slides for the whole step where
// the step loads it further: the elastic trial shear along the slip direction grows faster than
// mu dFn. Neutral loading sticks: a difference within rounding of the network's largest contact
// rate (kt |d_t| + mu kn |d_n|; a symmetric lattice moves its contacts across their shear by
// rounding alone) loads none. With `within_step` (the finite increments of the followed path) a
// contact below the limit that the step's elastic trial carries past it slides for the part of
// the step after it reaches the limit, along its shear there: the step's tangent is then the
// average of the two laws over the step, as the return mapping of advance_contact has it, instead
// of sticking for the whole step and sliding only from the next one.
SlipSet slip_set(const Network& net, const Eigen::VectorXd& x, const Vec6& w, double mu,
                 bool within_step) {
  std::vector<Vec3> d(net.contacts.size(), Vec3::Zero());
  double largest_rate = 0.0;
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    if (c.wall >= 0 || c.kt == 0.0)
      continue;
    d[k] = contact_displacement(net, c, x, w);
    const double normal_motion = c.normal.dot(d[k]);
    largest_rate = std::max(largest_rate, c.kt * (d[k] - normal_motion * c.normal).norm() +
                                              mu * c.kn * std::abs(normal_motion));
  }
  SlipSet out;
  for (int k = 0; k < static_cast<int>(net.contacts.size()); ++k) {
    const Contact& c = net.contacts[k];
    if (c.wall >= 0 || c.kt == 0.0 || (!c.at_limit && !within_step))
      continue;
    const double normal_motion = c.normal.dot(d[k]);
    if (c.at_limit) {
      const Vec3 t = c.shear.normalized();
      const double shear_rate = -c.kt * t.dot(d[k]);
      const double cap_rate = mu * c.kn * normal_motion;
      if (shear_rate - cap_rate > limit_tolerance * largest_rate)
        out.add(k, 1.0, t);
      continue;
    }
    if (const std::optional<Crossing> x = crossing(c, d[k], mu))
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
  Vec6 walls = Vec6::Zero(), forces = Vec6::Zero(); // of the answer: boundary DOFs and forces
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
    p.walls = c.walls;
    p.forces = c.forces;
    p.floppy = c.floppy;
    SlipSet next = slip_set(net, c.particles, c.walls, mu, within_step);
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

} // namespace
} // namespace g0lab::linear
