// Linear response of a specimen's contact network (DESIGN.md section 3): the tangent stiffness of
// the Hertz-Mindlin contacts on 6 DOF per clump (translation, small rotation about the centroid)
// plus one translational DOF per wall, solved for the drained triaxial probe along each axis and
// for uniaxial strain along each axis, without time stepping.
//
// What is solved:
// - per clump-clump contact K_c = kn n(x)n + kt (I - n(x)n) on the relative displacement of the
//   contact points (u + theta x arm); sphere-wall contacts normal-only (the probe's walls are
//   frictionless); kn and kt from contact/hertz_mindlin.hpp.
// - rattlers (clumps with fewer than 2 contacts, peeled iteratively) are removed: a dangling clump
//   adds no stiffness, so this is exact. Floppy modes that remain are fixed explicitly and counted:
//   first the null directions of each clump's own 6x6 block (e.g. the twist of a clump held by two
//   contacts), then every (near-)zero pivot of the Cholesky factor. Both are exact null vectors of
//   the PSD stiffness, so fixing them changes no wall force or strain.
// - contacts at the Coulomb limit slide (kt removed along the slip direction, the shear following
//   mu dFn) where the solved increment loads them further and stick where it unloads them; the set
//   is iterated to a fixed point per load case. A tangent with sliding contacts (their coupling
//   is not symmetric) or with the optional geometric (prestress) stiffness is solved by GMRES
//   preconditioned with the Cholesky factor in hand (linear/gmres.hpp, relative true residual
//   1e-6), and by sparse LU (UMFPACK) only if GMRES fails even on a fresh factor. The floppy
//   modes are those of the symmetric part and stay fixed in the prestressed solve.
// - the tangent at vanishing strain misses contacts that are near (not at) the limit and reach it
//   during a finite probe, so a specimen with many of them (loose, prepared with friction) is
//   stiffer there than in a dynamic probe to gamma = 1e-6. The triaxial probes are therefore also
//   followed in path_steps strain increments, each solved on the tangent of the contact state the
//   last one left (overlaps and shears advanced by the Hertz-Mindlin laws of the time stepper),
//   its sliding set found by Newton steps on the law over the increment (the fractions of the step
//   that contacts reaching the limit slide for, and their directions, move with the solution),
//   and the curve is fitted like the dynamic probe's (least squares, secant alongside). One
//   solver serves the whole path: the factor of an earlier increment preconditions the next
//   ones until GMRES needs more than 40 iterations on it. Only when
//   the tangent's own answer carries more than 1 in 1000 contacts to the limit
//   ("contacts_reaching_limit"): otherwise the tangent is the answer.
#pragma once

#include "g0lab/protocol/probe.hpp"
#include "g0lab/state/specimen.hpp"

#include <Eigen/Sparse>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace g0lab::linear {

struct StiffnessOptions {
  bool prestress = false;            // also solve with the geometric stiffness of the forces
  std::vector<int> axes = {2, 0, 1}; // triaxial probe axes; the first one is the top-level answer
  double strain = 1e-6;              // prescribed axial strain, compression positive
  int path_steps = 5;                // increments of the followed probe; 0: the tangent only
  double skin = 1e-4;                // neighbour-list skin used to find the touching contacts, m
  // Factors with at least this many non-zeros precondition GMRES on a single-precision copy: a
  // one-column solve is bound by the factor's memory traffic, which that halves (5.6 -> 2.7 ms on
  // the 5.7M-non-zero factor of a loose 4000-clump AR 2.5 specimen). Smaller factors stay in
  // cache and are used in double, exact to rounding.
  std::size_t single_precision_nonzeros = std::size_t{1} << 20;
};

// Throws InputError, naming the key ("stiffness.path_steps", ...), for options the solve rejects.
void check_stiffness_options(const StiffnessOptions& options);

// Shear modulus (Pa) and Poisson's ratio of one answer.
struct Moduli {
  double g0 = 0.0, nu0 = 0.0;
};

// The triaxial probe (or a periodic cell's strain column) followed in path_steps increments (with
// the geometric stiffness between walls).
struct FollowedPath {
  LevelResult fit; // least-squares and secant moduli over the path, as the probe fits
  // The boundary DOFs (wall displacements or cell strain) at the path's end, and their forces.
  Eigen::Matrix<double, 6, 1> boundary = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> boundary_forces = boundary;
  std::size_t max_sliding = 0; // largest sliding set of an increment
  int increments = 0;
  bool converged = true;
  double unconverged_change = 0.0; // the largest last answer change of an unconverged increment
  int factorizations = 0, gmres_iterations = 0, lu_factorizations = 0; // its cost
};

// The tangents with the geometric stiffness (StiffnessOptions::prestress).
struct PrestressTangent {
  Moduli answer;         // sliding set iterated
  double g0_no_slip = 0; // Pa
  std::size_t sliding_contacts = 0;
  double change = 0.0; // answer.g0 / the plain tangent's g0 - 1
};

// The answers of the triaxial probe along one axis.
struct AxisStiffness {
  int axis = 2;
  Moduli tangent; // at vanishing strain, the sliding set iterated to its fixed point
  Moduli no_slip;
  std::size_t sliding_contacts = 0; // the tangent's sliding set
  int slip_iterations = 0;
  bool slip_converged = true;
  int floppy_modes = 0;
  int contacts_reaching_limit = 0; // carried to the Coulomb cap by the tangent's own answer
  // Every contact sticking, with the geometric stiffness where the answer is the path.
  Moduli elastic;
  bool elastic_prestress = false;
  std::optional<FollowedPath> path;        // followed when the tangent carries contacts to the cap
  std::optional<Moduli> path_no_prestress; // with prestress and a path: the path without it
  std::optional<PrestressTangent> prestress_tangent;
  // With prestress: the answer with the geometric stiffness (the path where there is one, else
  // prestress_tangent) and its change against the same answer without it.
  std::optional<Moduli> prestress;
  double prestress_change = 0.0;

  // The answer: the path's least-squares fit where it was followed, else the tangent.
  Moduli answer() const { return path ? Moduli{path->fit.g0, path->fit.nu0} : tangent; }
  bool converged() const { return slip_converged && (!path || path->converged); }
};

// The stiffness tensor of a periodic specimen, Voigt order (xx, yy, zz, yz, xz, xy; engineering
// shear strains), Pa, without the geometric stiffness of the forces: relaxed (the clumps at
// equilibrium under each imposed strain, every contact sticking), coulomb (the same with the
// Coulomb limit: column j is the response to the strain component j of -strain, compression for
// the normal ones, the others held at zero; the tangent with its sliding set iterated, or where
// that carries more than 1 in 1000 contacts to the limit the secant of the path followed in
// path_steps increments as the triaxial probe is; not symmetric, and it depends on the sign of
// the strain) and affine (the clumps following the strain, an upper bound).
struct CellTensor {
  Eigen::Matrix<double, 6, 6> relaxed = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> coulomb = relaxed;
  Eigen::Matrix<double, 6, 6> affine = relaxed;
  std::array<std::size_t, 6> sliding_contacts{}; // per column, of its tangent
  std::array<int, 6> contacts_reaching_limit{};  // per column, carried there by its tangent
  std::array<bool, 6> followed{};                // per column: the path's secant
  bool slip_converged = true;
  std::size_t contacts = 0, contacts_at_limit = 0;
  int rattlers_removed = 0, floppy_modes = 0, dofs = 0;
  double solve_time_s = 0.0;
};

struct StiffnessReport {
  StiffnessOptions options;
  std::vector<AxisStiffness> axes; // in the order of options.axes; the first is the answer
  // d_sigma_i/d_eps_j, Pa: column j from uniaxial strain along j with the other four walls fixed,
  // with sliding, without, and (options.prestress) with the geometric stiffness.
  std::array<Vec3, 3> normal{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  std::array<Vec3, 3> normal_no_slip = normal, normal_prestress = normal;
  std::array<std::size_t, 3> normal_sliding{}; // sliding contacts of each column
  bool rotation_locked = false;
  bool free_shears = false; // periodic: the triaxial probes held the cell's shear stresses
  std::size_t contacts = 0, wall_contacts = 0, contacts_at_limit = 0;
  int rattlers_removed = 0, floppy_modes = 0, dofs = 0, factorizations = 0;
  std::int64_t nonzeros = 0;
  double factor_nonzeros = 0.0;
  double solve_time_s = 0.0;
  std::optional<CellTensor> tensor; // a periodic specimen's

  bool slip_converged() const;
  bool path_followed() const;
};

// The linear response of a specimen: per probe axis G0 and nu0 of the followed probe (least
// squares and secant), of the tangent at vanishing strain (sliding set iterated) and with no
// slip, the sliding set and its iteration count, the largest sliding set along the path; the
// elastic answer (every contact sticking, with the geometric stiffness where the answer is a
// followed path, so that it differs from the answer only by what the contacts at the Coulomb
// limit take away); the normal-stiffness block; matrix size, rattlers, floppy modes and solve
// time. The followed path always includes the geometric stiffness of the contact forces and the
// change of the wall areas under the constant lateral stress (as the dynamic probe does). With
// prestress they are added to the tangents too, and the answer with them is compared with the
// path followed without them or the plain tangent. Clumps stay rotation-free if the specimen has
// rotation_locked. A periodic specimen's probes are the cell's (the axial strain imposed, the
// lateral normal stresses held, the shear strains zero or, where the cell controls its shear
// stresses, those stresses held), and its report carries the cell's tensor. Throws InputError
// for bad options, RunError for a specimen it cannot solve. io/stiffness_file writes it as
// stiffness.json.
StiffnessReport stiffness_report(const Specimen& specimen, const StiffnessOptions& options);

// Engineering constants of a 6x6 stiffness: Young's moduli E_i = 1/S_ii, shear moduli G_yz, G_xz,
// G_xy = 1/S_44.., Poisson's ratios nu_ij = -S_ij / S_ii (strain along j under stress along i),
// the drained triaxial probe's G0 and nu0 along each axis (lateral stresses held), and the
// Zener ratio 2 mean(C_44..) / (mean(C_11..) - mean(C_12..)), 1 for an isotropic tensor.
struct EngineeringConstants {
  Vec3 young = Vec3::Zero();
  Vec3 shear = Vec3::Zero(); // G_yz, G_xz, G_xy
  Mat3 poisson = Mat3::Zero();
  Vec3 triaxial_g0 = Vec3::Zero(), triaxial_nu0 = Vec3::Zero();
  double zener = 0.0;
};
EngineeringConstants engineering_constants(const Eigen::Matrix<double, 6, 6>& stiffness);
// The tensor alone (options.strain and skin). Throws RunError for a walled specimen.
CellTensor cell_tensor(const Specimen& specimen, const StiffnessOptions& options);

// What a user should know about a report's answer (sliding sets that did not settle), one
// sentence each; empty when there is nothing.
std::vector<std::string> stiffness_warnings(const StiffnessReport& report);

// No-slip tangent of every touching contact (rattlers kept, no constraints) on the unscaled DOFs
// (u, theta) of each clump followed by the six walls (displacement along +axis): the increment of
// the generalised contact forces (force, torque about the centroid, force on a wall along +axis)
// is -K dq. With prestress the geometric stiffness is included. A periodic specimen's last six
// DOFs are its cell's strain (Voigt), whose generalised force is the volume times the contacts'
// compressive stress (minus the virial). For tests and diagnostics.
Eigen::SparseMatrix<double> contact_tangent(const Specimen& specimen, double skin, bool prestress);

// One contact's law over a load step of relative contact displacement d (body 1 minus body 2)
// as the followed path has it: a contact whose elastic trial shear leaves the Coulomb cap within
// the step sticks up to there and then slides along its shear at that point, the cap following
// mu dFn. `force` is the increment of the force on body 1, `derivative` its derivative with
// respect to d (the Newton step's tangent). Contact state: unit normal from body 1 to body 2,
// kn, kt, Fn and the shear force on body 1 (below the cap). For tests and diagnostics.
struct StepLaw {
  bool crosses = false; // the trial shear leaves the cap within the step
  double sliding_fraction = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero(); // of the slip
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Matrix3d derivative = Eigen::Matrix3d::Zero();
};
StepLaw crossing_step_law(const Eigen::Vector3d& normal, double kn, double kt, double fn,
                          const Eigen::Vector3d& shear, double mu, const Eigen::Vector3d& d);

} // namespace g0lab::linear
