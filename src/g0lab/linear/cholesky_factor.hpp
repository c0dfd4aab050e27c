// The CHOLMOD factor of the symmetric tangent, with its floppy pivots fixed, and its
// single-precision copy for big factors.
#pragma once

#include "g0lab/linear/assembly.hpp"

// Internal to linear/stiffness_solver.cpp, the one file that includes it: like the rest of the
// solver it has internal linkage.
namespace g0lab::linear {
namespace {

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

} // namespace
} // namespace g0lab::linear
