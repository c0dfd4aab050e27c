#include "g0lab/linear/gmres.hpp"

#include <gtest/gtest.h>

#include <random>

namespace g0lab::linear {
namespace {

// The shape of the stiffness solves: A = S - U V^T with S symmetric positive definite (its
// Cholesky factor the preconditioner) and a rank-r non-symmetric coupling.
struct Problem {
  Eigen::MatrixXd s, a;
  Eigen::LLT<Eigen::MatrixXd> factor;
};

Problem problem(int n, int rank, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const auto random = [&](int rows, int cols) {
    return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return normal(rng); });
  };
  const Eigen::MatrixXd g = random(n, n);
  Problem p;
  p.s = g * g.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  p.a = p.s - 0.3 * std::sqrt(double(n)) * random(n, rank) * random(rank, n);
  p.factor.compute(p.s);
  return p;
}

GmresResult solve(const Problem& p, const Eigen::MatrixXd& b, Eigen::MatrixXd& x,
                  const GmresOptions& options) {
  return gmres([&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd { return p.a * z; },
               [&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd { return p.factor.solve(z); }, b, x,
               options);
}

TEST(Gmres, SolvesEveryColumnToTheToleranceOfItsTrueResidual) {
  const Problem p = problem(120, 6, 1);
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(120, 3);
  b.col(1).setZero(); // a zero load has the zero answer, whatever the start
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(120, 3);
  const GmresResult r = solve(p, b, x, {1e-10, 50, 300});
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(x.col(1).norm(), 0.0);
  const Eigen::MatrixXd exact = p.a.fullPivLu().solve(b);
  for (int j : {0, 2}) {
    EXPECT_LE((b.col(j) - p.a * x.col(j)).norm(), 1e-10 * b.col(j).norm());
    // The error is at most the residual times the condition number (here ~1e2-1e3).
    EXPECT_LT((x.col(j) - exact.col(j)).norm(), 1e-6 * exact.col(j).norm());
  }
  EXPECT_LE(r.max_residual, 1e-10);
  // Right-preconditioned by S, A has the eigenvalue 1 except on the coupling's rank-6 subspace:
  // GMRES ends within rank + 1 iterations (plus one per rounding-limited stage).
  EXPECT_LE(r.iterations, 6 + 3);
}

TEST(Gmres, RestartsWhenItsCycleIsShorterThanTheConvergence) {
  const Problem p = problem(150, 30, 2);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(150, 2);
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(150, 2), restarted = full;
  ASSERT_TRUE(solve(p, b, full, {1e-9, 60, 400}).converged);
  const GmresResult r = solve(p, b, restarted, {1e-9, 8, 400});
  ASSERT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 8); // it did restart
  EXPECT_LE((b - p.a * restarted).colwise().norm().maxCoeff(),
            1e-9 * b.colwise().norm().maxCoeff());
  EXPECT_LT((restarted - full).norm(), 1e-6 * full.norm());
}

TEST(Gmres, AWarmStartNeedsFewerIterations) {
  const Problem p = problem(150, 30, 3);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(150, 1);
  Eigen::MatrixXd cold = Eigen::MatrixXd::Zero(150, 1);
  const int from_zero = solve(p, b, cold, {1e-10, 60, 400}).iterations;
  Eigen::MatrixXd warm = cold + 1e-6 * Eigen::MatrixXd::Random(150, 1).cwiseProduct(cold);
  const int from_near = solve(p, b, warm, {1e-10, 60, 400}).iterations;
  EXPECT_LT(from_near, from_zero);
}

// The solution is built from the preconditioned vectors themselves, so a preconditioner that
// changes between applications (here two different SPD approximations in turn, far more than the
// rounding of a single-precision factor) still gives the answer in one cycle; an update that
// applied the last preconditioner to the basis would leave the Arnoldi relation and need restarts.
TEST(Gmres, AChangingPreconditionerStillConvergesInOneCycle) {
  const Problem p = problem(120, 6, 5);
  const Eigen::LLT<Eigen::MatrixXd> other(1.5 * p.s + Eigen::MatrixXd::Identity(120, 120));
  int calls = 0;
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(120, 2);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(120, 2);
  const GmresResult r = gmres([&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd { return p.a * z; },
                              [&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd {
                                return ++calls % 2 ? p.factor.solve(z) : other.solve(z);
                              },
                              b, x, {1e-10, 60, 60});
  ASSERT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 60);
  EXPECT_LE((b - p.a * x).colwise().norm().maxCoeff(), 1e-10 * b.colwise().norm().maxCoeff());
}

TEST(Gmres, ReportsAnUnconvergedSolveWithItsTrueResidual) {
  const Problem p = problem(150, 30, 4);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(150, 1);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(150, 1);
  const GmresResult r = solve(p, b, x, {1e-12, 5, 5});
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 5);
  EXPECT_NEAR(r.max_residual, (b - p.a * x).norm() / b.norm(), 1e-12);
  EXPECT_GT(r.max_residual, 1e-12);
}

TEST(Gmres, ASingularMatrixIsNotReportedConverged) {
  // A zero column: the Krylov space breaks down at once and the least-squares step divides by
  // zero. The NaN that leaves must not pass the residual test.
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(10, 10);
  a(0, 0) = 0.0;
  const Eigen::MatrixXd b = Eigen::VectorXd::Unit(10, 0);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(10, 1);
  const GmresResult r = gmres([&](const Eigen::MatrixXd& z) -> Eigen::MatrixXd { return a * z; },
                              [](const Eigen::MatrixXd& z) { return z; }, b, x, {1e-10, 5, 20});
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.max_residual <= 1e-10);
}

} // namespace
} // namespace g0lab::linear
