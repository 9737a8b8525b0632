#include "supercav/qp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using namespace supercav;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double inf = std::numeric_limits<double>::infinity();

// Largest violation of the KKT conditions of `p` at `s`: stationarity, primal
// feasibility, the multipliers' signs and complementary slackness.
double kkt_residual(const QpProblem& p, const QpSolution& s) {
  const VectorXd gx = p.G * s.x;
  double worst = (p.H * s.x + p.f - s.box_multipliers - p.G.transpose() * s.row_multipliers).cwiseAbs().maxCoeff();
  const auto check = [&](double value, double lo, double hi, double y) {
    worst = std::max({worst, lo - value, value - hi});
    // y > 0 only on an active lower bound, y < 0 only on an active upper bound.
    if (y > 0) worst = std::max(worst, std::isinf(lo) ? y : y * (value - lo));
    if (y < 0) worst = std::max(worst, std::isinf(hi) ? -y : -y * (hi - value));
  };
  for (Eigen::Index i = 0; i < s.x.size(); ++i) check(s.x[i], p.lower[i], p.upper[i], s.box_multipliers[i]);
  for (Eigen::Index i = 0; i < gx.size(); ++i) check(gx[i], p.row_lower[i], p.row_upper[i], s.row_multipliers[i]);
  return worst;
}

TEST(QpSolver, UnconstrainedEqualsTheLinearSolve) {
  QpProblem p(3, 0);
  p.H << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  p.f << 1, -2, 3;
  QpSolver solver(3, 0);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  const VectorXd expected = p.H.ldlt().solve(-p.f);
  EXPECT_LT((s.x - expected).norm(), 1e-14);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_NEAR(s.objective, 0.5 * p.f.dot(expected), 1e-14);  // -f^T H^-1 f / 2
}

TEST(QpSolver, ActiveUpperBoundHasANegativeMultiplier) {
  // min x^2/2 - 2x with x <= 1: x = 1, H x + f = -1 is the bound's multiplier.
  QpProblem p(1, 0);
  p.f << -2;
  p.upper << 1;
  QpSolver solver(1, 0);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  EXPECT_DOUBLE_EQ(s.x[0], 1.0);
  EXPECT_DOUBLE_EQ(s.box_multipliers[0], -1.0);
  EXPECT_DOUBLE_EQ(s.objective, -1.5);
}

TEST(QpSolver, HandWorkedRowConstraint) {
  // min (x1^2 + x2^2)/2 - x1 - x2 with x1 + x2 <= 1: by symmetry x = (1/2, 1/2),
  // and H x + f = (-1/2, -1/2) = G^T y gives y = -1/2.
  QpProblem p(2, 1);
  p.f << -1, -1;
  p.G << 1, 1;
  p.row_upper << 1;
  QpSolver solver(2, 1);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  EXPECT_NEAR(s.x[0], 0.5, 1e-15);
  EXPECT_NEAR(s.x[1], 0.5, 1e-15);
  EXPECT_NEAR(s.row_multipliers[0], -0.5, 1e-15);
  EXPECT_NEAR(s.objective, -0.75, 1e-15);
}

TEST(QpSolver, DropsAConstraintWhoseMultiplierTurnsNegative) {
  // min |x - c|^2/2 with c = (1.5, 0.1), x1 <= 1 and 0.1 (x1 + x2) <= 0. The bound
  // is violated most at c (0.5 against 0.16) and is added first; adding the row
  // then drives the bound's multiplier to zero, so it is dropped. The optimum is
  // the projection onto the row alone, c - 0.8 (1, 1) = (0.7, -0.7), and
  // x - c = (-0.8, -0.8) = y (0.1, 0.1) gives the row multiplier y = -8.
  QpProblem p(2, 1);
  p.f << -1.5, -0.1;
  p.upper << 1, inf;
  p.G << 0.1, 0.1;
  p.row_upper << 0;
  QpSolver solver(2, 1);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  EXPECT_NEAR(s.x[0], 0.7, 1e-15);
  EXPECT_NEAR(s.x[1], -0.7, 1e-15);
  EXPECT_NEAR(s.row_multipliers[0], -8.0, 1e-13);
  EXPECT_EQ(s.box_multipliers[0], 0.0);
  EXPECT_EQ(s.iterations, 3);  // add the bound, drop it, add the row
}

TEST(QpSolver, EqualBoundsFixTheVariable) {
  QpProblem p(2, 1);
  p.f << 1, 1;
  p.lower << 0.3, -inf;
  p.upper << 0.3, inf;
  p.G << 1, -1;
  p.row_lower << 0.0;
  p.row_upper << 0.0;  // x2 = x1
  QpSolver solver(2, 1);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  EXPECT_NEAR(s.x[0], 0.3, 1e-15);
  EXPECT_NEAR(s.x[1], 0.3, 1e-15);
  EXPECT_LT(kkt_residual(p, s), 1e-14);
}

TEST(QpSolver, ReportsInfeasibleAndNotConvex) {
  QpProblem p(2, 1);
  p.lower << 1, -inf;
  p.G << 1, 1;
  p.row_upper << 0;
  p.upper << inf, -2;  // x1 >= 1, x2 <= -2, x1 + x2 <= 0 is feasible ...
  QpSolver solver(2, 1);
  EXPECT_EQ(solver.solve(p).status, QpStatus::optimal);
  p.row_lower << 0;  // ... but x1 + x2 = 0 with x2 <= -2 needs x1 >= 2: still feasible
  EXPECT_EQ(solver.solve(p).status, QpStatus::optimal);
  p.upper << 1.5, -2;  // now x1 <= 1.5 < 2
  EXPECT_EQ(solver.solve(p).status, QpStatus::infeasible);

  QpProblem q(2, 0);
  q.H << 1, 0, 0, -1;
  EXPECT_EQ(QpSolver(2, 0).solve(q).status, QpStatus::not_convex);
}

TEST(QpSolver, RedundantRowsDoNotBreakTheFactorisation) {
  QpProblem p(2, 3);
  p.f << -4, -4;
  p.G << 1, 1, 1, 1, 2, 2;
  p.row_upper << 1, 1, 2;
  QpSolver solver(2, 3);
  const QpSolution& s = solver.solve(p);
  ASSERT_EQ(s.status, QpStatus::optimal);
  EXPECT_NEAR(s.x[0], 0.5, 1e-14);
  EXPECT_NEAR(s.x[1], 0.5, 1e-14);
  EXPECT_LT(kkt_residual(p, s), 1e-13);
}

TEST(QpSolver, RandomProblemsSatisfyKkt) {
  // Random strictly convex problems around a known feasible point, so that some
  // constraints bind and the KKT conditions are the check.
  std::mt19937 rng(20240611);
  std::normal_distribution<double> normal;
  const auto random = [&](Eigen::Index r, Eigen::Index c) {
    return MatrixXd(MatrixXd::NullaryExpr(r, c, [&] { return normal(rng); }));
  };
  int with_active = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 12, m = trial % 20;
    QpProblem p(n, m);
    const MatrixXd F = random(n, n);
    p.H = F * F.transpose() + 0.1 * MatrixXd::Identity(n, n);
    p.f = 5.0 * random(n, 1);
    const VectorXd feasible = random(n, 1);
    p.lower = feasible.array() - 0.5;
    p.upper = feasible.array() + 0.5;
    if (trial % 3 == 0) p.lower.setConstant(-inf);
    p.G = random(m, n);
    const VectorXd gx = p.G * feasible;
    p.row_lower = gx.array() - 0.3;
    p.row_upper = gx.array() + 0.3;
    QpSolver solver(n, m);
    const QpSolution& s = solver.solve(p);
    ASSERT_EQ(s.status, QpStatus::optimal) << "trial " << trial;
    EXPECT_LT(kkt_residual(p, s), 1e-9) << "trial " << trial;
    with_active += (s.box_multipliers.cwiseAbs().maxCoeff() > 0 ||
                    (m > 0 && s.row_multipliers.cwiseAbs().maxCoeff() > 0));
  }
  EXPECT_GT(with_active, 150);
}

TEST(QpSolver, RefusesAProblemOfAnotherSize) {
  QpSolver solver(2, 1);
  EXPECT_THROW(solver.solve(QpProblem(3, 1)), std::invalid_argument);
}

TEST(QpProblemJson, RoundTripsWithInfiniteBounds) {
  QpProblem p(2, 1);
  p.H << 2, 0.5, 0.5, 1;
  p.f << 0.1, -0.2;
  p.upper << 1, inf;
  p.G << 1, -1;
  p.row_lower << -0.25;
  const QpProblem q = qp_problem_from_json(nlohmann::json::parse(qp_problem_json(p).dump()));
  EXPECT_EQ(q.H, p.H);
  EXPECT_EQ(q.f, p.f);
  EXPECT_EQ(q.lower, p.lower);
  EXPECT_EQ(q.upper, p.upper);
  EXPECT_EQ(q.G, p.G);
  EXPECT_EQ(q.row_lower, p.row_lower);
  EXPECT_EQ(q.row_upper, p.row_upper);
}

}  // namespace
