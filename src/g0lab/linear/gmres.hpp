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

namespace gmres_detail {

// One column's Arnoldi process over a cycle of at most m steps, its Hessenberg matrix kept
// upper triangular by Givens rotations as it grows.
struct Arnoldi {
  Eigen::MatrixXd basis, hessenberg; // n x (m + 1), (m + 1) x m
  Eigen::MatrixXd preconditioned;    // n x m: M^-1 of the basis vectors
  Eigen::VectorXd g, cosine, sine;   // rotated residual and the Givens rotations
  int steps = 0;
  bool running = false;

  void start(const Eigen::Ref<const Eigen::VectorXd>& residual, int m) {
    const double beta = residual.norm();
    basis.resize(residual.size(), m + 1);
    preconditioned.resize(residual.size(), m);
    hessenberg.setZero(m + 1, m);
    g.setZero(m + 1);
    cosine.setZero(m);
    sine.setZero(m);
    basis.col(0) = residual / beta;
    g[0] = beta;
    steps = 0;
    running = true;
  }

  // Step k: z = M^-1 v_k and u = A z (orthogonalised in place). Stops the column once the
  // rotated residual is below `stop` (or the Krylov space is exhausted).
  void extend(int k, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd u, double stop) {
    const int m = static_cast<int>(cosine.size());
    preconditioned.col(k) = z;
    // Classical Gram-Schmidt twice: as stable as the modified form, in matrix-vector products.
    Eigen::VectorXd h = basis.leftCols(k + 1).transpose() * u;
    u -= basis.leftCols(k + 1) * h;
    const Eigen::VectorXd h2 = basis.leftCols(k + 1).transpose() * u;
    u -= basis.leftCols(k + 1) * h2;
    h += h2;
    const double norm = u.norm();
    hessenberg.col(k).head(k + 1) = h;
    hessenberg(k + 1, k) = norm;
    for (int r = 0; r < k; ++r) {
      const double top = hessenberg(r, k), bottom = hessenberg(r + 1, k);
      hessenberg(r, k) = cosine[r] * top + sine[r] * bottom;
      hessenberg(r + 1, k) = -sine[r] * top + cosine[r] * bottom;
    }
    const double top = hessenberg(k, k), radius = std::hypot(top, norm);
    cosine[k] = radius > 0.0 ? top / radius : 1.0;
    sine[k] = radius > 0.0 ? norm / radius : 0.0;
    hessenberg(k, k) = radius;
    hessenberg(k + 1, k) = 0.0;
    g[k + 1] = -sine[k] * g[k];
    g[k] *= cosine[k];
    steps = k + 1;
    if (std::abs(g[k + 1]) <= stop || norm == 0.0)
      running = false;
    else if (k + 1 < m)
      basis.col(k + 1) = u / norm;
  }

  // The cycle's correction to the column's solution, from the preconditioned vectors.
  void update(Eigen::Ref<Eigen::VectorXd> x) {
    const int s = steps;
    const Eigen::VectorXd y =
        hessenberg.topLeftCorner(s, s).template triangularView<Eigen::Upper>().solve(g.head(s));
    x += preconditioned.leftCols(s) * y;
    running = false;
  }
};

} // namespace gmres_detail

// Solves A X = B, starting from X (its size must match B). `apply(Z)` returns A Z and
// `precondition(Z)` returns M^-1 Z, both for a block of columns.
template <class Apply, class Precondition>
GmresResult gmres(const Apply& apply, const Precondition& precondition, const Eigen::MatrixXd& b,
                  Eigen::MatrixXd& x, const GmresOptions& options) {
  using Eigen::MatrixXd;
  const int n = static_cast<int>(b.rows()), columns = static_cast<int>(b.cols());
  const int m = std::max(1, options.restart);
  std::vector<double> scale(columns);
  for (int j = 0; j < columns; ++j) {
    scale[j] = b.col(j).norm();
    if (scale[j] == 0.0)
      x.col(j).setZero(); // exact, and the test below never divides by zero
  }

  std::vector<gmres_detail::Arnoldi> runs(columns);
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
    for (int j : open)
      runs[j].start(residual.col(j), m);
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
      // The rotated residual estimates the true one; the restart checks the latter. Stop a
      // little below the target so that rounding in the update does not cost a whole cycle.
      for (std::size_t i = 0; i < step.size(); ++i)
        runs[step[i]].extend(k, z.col(i), w.col(i), 0.5 * options.tolerance * scale[step[i]]);
    }
    for (int j : open)
      runs[j].update(x.col(j));
  }
}

} // namespace g0lab::linear
