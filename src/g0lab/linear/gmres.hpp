// Restarted flexible GMRES (right preconditioning, the preconditioned vectors kept), run on every
// column of a right-hand side at once.
//
// Why this shape: the non-symmetric tangents of the linear solve (sliding contacts, geometric
// stiffness) differ from a symmetric positive definite matrix that has a Cholesky factor only in
// the contacts that slide. That factor is a strong preconditioner, and one pass over it serves
// all columns of a block, so the columns' Arnoldi processes advance in lockstep and share each
// preconditioner application. Right preconditioning keeps the residual that is tested the true
// one, and each restart recomputes it from scratch, so a column is reported converged only when
// |b - A x| <= tolerance |b| holds for the x that is returned. The solution is updated from the
// preconditioned vectors themselves (flexible GMRES), so a preconditioner that is linear only to
// rounding (a single-precision factor) is no error in the update.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace g0lab::linear {

struct GmresOptions {
  double tolerance = 1e-10; // relative true residual per column
  int restart = 50;         // Krylov vectors per cycle
  int max_iterations = 300; // preconditioned products per column, over all cycles
};

struct GmresResult {
  int iterations = 0;        // block iterations, one preconditioner application each
  bool converged = false;    // every column met the tolerance
  double max_residual = 0.0; // largest relative true residual at return
};

// Solves A X = B, starting from X (its size must match B). `apply(Z)` returns A Z and
// `precondition(Z)` returns M^-1 Z, both for a block of columns.
template <class Apply, class Precondition>
GmresResult gmres(const Apply& apply, const Precondition& precondition, const Eigen::MatrixXd& b,
                  Eigen::MatrixXd& x, const GmresOptions& options) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const int n = static_cast<int>(b.rows()), columns = static_cast<int>(b.cols());
  const int m = std::max(1, options.restart);
  std::vector<double> scale(columns);
  for (int j = 0; j < columns; ++j) {
    scale[j] = b.col(j).norm();
    if (scale[j] == 0.0)
      x.col(j).setZero(); // exact, and the test below never divides by zero
  }

  struct Arnoldi {
    MatrixXd basis, hessenberg; // n x (m + 1), (m + 1) x m
    MatrixXd preconditioned;    // n x m: M^-1 of the basis vectors
    VectorXd g, cosine, sine;   // rotated residual and the Givens rotations
    int steps = 0;
    bool running = false;
  };
  std::vector<Arnoldi> runs(columns);
  GmresResult out;
  for (;;) {
    const MatrixXd residual = b - apply(x);
    std::vector<int> open;
    out.max_residual = 0.0;
    for (int j = 0; j < columns; ++j) {
      if (scale[j] == 0.0)
        continue;
      const double r = residual.col(j).norm() / scale[j];
      if (std::isnan(r) || r > out.max_residual)
        out.max_residual = r; // a NaN (a singular A) stays
      if (!(r <= options.tolerance))
        open.push_back(j);
    }
    if (open.empty()) {
      out.converged = true;
      return out;
    }
    if (out.iterations >= options.max_iterations)
      return out;
    for (int j : open) {
      Arnoldi& a = runs[j];
      const double beta = residual.col(j).norm();
      a.basis.resize(n, m + 1);
      a.preconditioned.resize(n, m);
      a.hessenberg.setZero(m + 1, m);
      a.g.setZero(m + 1);
      a.cosine.setZero(m);
      a.sine.setZero(m);
      a.basis.col(0) = residual.col(j) / beta;
      a.g[0] = beta;
      a.steps = 0;
      a.running = true;
    }
    for (int k = 0; k < m && out.iterations < options.max_iterations; ++k) {
      std::vector<int> step;
      for (int j : open)
        if (runs[j].running)
          step.push_back(j);
      if (step.empty())
        break;
      MatrixXd v(n, step.size());
      for (std::size_t i = 0; i < step.size(); ++i)
        v.col(i) = runs[step[i]].basis.col(k);
      const MatrixXd z = precondition(v);
      const MatrixXd w = apply(z);
      ++out.iterations;
      for (std::size_t i = 0; i < step.size(); ++i) {
        Arnoldi& a = runs[step[i]];
        a.preconditioned.col(k) = z.col(i);
        VectorXd u = w.col(i);
        // Classical Gram-Schmidt twice: as stable as the modified form, in matrix-vector products.
        VectorXd h = a.basis.leftCols(k + 1).transpose() * u;
        u -= a.basis.leftCols(k + 1) * h;
        const VectorXd h2 = a.basis.leftCols(k + 1).transpose() * u;
        u -= a.basis.leftCols(k + 1) * h2;
        h += h2;
        const double norm = u.norm();
        a.hessenberg.col(k).head(k + 1) = h;
        a.hessenberg(k + 1, k) = norm;
        for (int r = 0; r < k; ++r) {
          const double top = a.hessenberg(r, k), bottom = a.hessenberg(r + 1, k);
          a.hessenberg(r, k) = a.cosine[r] * top + a.sine[r] * bottom;
          a.hessenberg(r + 1, k) = -a.sine[r] * top + a.cosine[r] * bottom;
        }
        const double top = a.hessenberg(k, k), radius = std::hypot(top, norm);
        a.cosine[k] = radius > 0.0 ? top / radius : 1.0;
        a.sine[k] = radius > 0.0 ? norm / radius : 0.0;
        a.hessenberg(k, k) = radius;
        a.hessenberg(k + 1, k) = 0.0;
        a.g[k + 1] = -a.sine[k] * a.g[k];
        a.g[k] *= a.cosine[k];
        a.steps = k + 1;
        // The rotated residual estimates the true one; the restart checks the latter. Stop a
        // little below the target so that rounding in the update does not cost a whole cycle.
        if (std::abs(a.g[k + 1]) <= 0.5 * options.tolerance * scale[step[i]] || norm == 0.0)
          a.running = false;
        else if (k + 1 < m)
          a.basis.col(k + 1) = u / norm;
      }
    }
    for (int j : open) {
      Arnoldi& a = runs[j];
      const int s = a.steps;
      const VectorXd y =
          a.hessenberg.topLeftCorner(s, s).template triangularView<Eigen::Upper>().solve(
              a.g.head(s));
      x.col(j) += a.preconditioned.leftCols(s) * y;
      a.running = false;
    }
  }
}

} // namespace g0lab::linear
