// The followed probe: the triaxial probe in strain increments, each on the tangent of the state the
// last left, contacts advanced by the time stepper's laws, the curve fitted like the dynamic one.
#pragma once

#include "g0lab/linear/slip_iteration.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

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

// A load case followed in `steps` equal increments to `strain`: each is solved on the tangent of
// the contact state the previous ones left (sliding set iterated), so contacts that are near the
// Coulomb limit and reach it during the probe slide from then on, as in the dynamic probe. A
// triaxial probe's curve is fitted exactly like the dynamic one; every path sums its boundary
// DOFs and forces (a periodic cell's tensor column is their secant).
FollowedPath follow_probe(const Network& start, const Boundary& b, const LoadCase& load,
                          double strain, int steps, const Material& material, bool rotation_locked,
                          bool prestress, std::size_t single_from) {
  const int axis = load.axis;
  Network net = start;
  FollowedPath out;
  std::vector<ProbePoint> curve(1);
  for (int a = 0; a < 3; ++a)
    curve[0].stress[a] = b.stress[a];
  SlipSet sliding;
  // One solver for the whole path: its last factor preconditions the next increment's solves.
  Solver solver(net, material, rotation_locked, single_from);
  for (int s = 1; s <= steps; ++s) {
    Vec6 w;
    Eigen::VectorXd x;
    const LoadAnswer p = iterate_slip(solver, net, b, load, strain / steps, prestress, sliding,
                                      material.friction, true, &w, &x);
    out.converged = out.converged && p.converged;
    if (!p.converged)
      out.unconverged_change = std::max(out.unconverged_change, p.change);
    out.max_sliding = std::max(out.max_sliding, p.sliding.size());
    out.boundary += p.walls;
    out.boundary_forces += p.forces;
    ProbePoint point = curve.back();
    for (int a = 0; a < 3; ++a) {
      point.strain[a] += p.answer.strain[a];
      point.stress[a] += p.answer.stress[a];
    }
    if (load.triaxial) {
      const auto lat = std::array<int, 2>{(axis + 1) % 3, (axis + 2) % 3};
      point.gamma = point.strain[axis] - 0.5 * (point.strain[lat[0]] + point.strain[lat[1]]);
    }
    curve.push_back(point);
    advance_contacts(net, w, x, material);
    solver.network_advanced();
    sliding = slip_set(net, x, w, material.friction, true); // the next increment starts from it
    ++out.increments;
  }
  out.factorizations = solver.factorizations();
  out.gmres_iterations = solver.gmres_iterations();
  out.lu_factorizations = solver.lu_factorizations();
  if (load.triaxial)
    out.fit = fit_probe(curve, axis, std::abs(curve.back().gamma));
  return out;
}

} // namespace
} // namespace g0lab::linear
