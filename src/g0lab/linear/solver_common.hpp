// Types and tolerances shared by the parts of the linear-response solver
// (linear/stiffness_solver.hpp).
#pragma once

#include "g0lab/analysis/state_measures.hpp"
#include "g0lab/contact/contact_geometry.hpp"
#include "g0lab/contact/hertz_mindlin.hpp"
#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/linear/gmres.hpp"
#include "g0lab/neighbor/neighbor_list.hpp"
#include "g0lab/protocol/probe.hpp"
#include "g0lab/state/specimen.hpp"

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <array>
#include <cholmod.h>
#include <cmath>
#include <deque>
#include <fmt/format.h>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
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

} // namespace
} // namespace g0lab::linear
