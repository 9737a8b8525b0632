#include "supercav/linear_systems.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

namespace {

using namespace supercav;
using Complex = std::complex<double>;

constexpr double tol = default_rank_tolerance;

MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) M(i, j) = normal(rng);
  }
  return M;
}

// Monic polynomial coefficients, lowest power first, from its roots (complex
// roots in conjugate pairs, so the coefficients are real).
std::vector<double> polynomial_from_roots(const std::vector<Complex>& roots) {
  std::vector<Complex> c{1.0};
  for (const Complex& r : roots) {
    std::vector<Complex> next(c.size() + 1, 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) {
      next[k + 1] += c[k];
      next[k] -= r * c[k];
    }
    c = next;
  }
  std::vector<double> out;
  for (const Complex& x : c) out.push_back(x.real());
  return out;
}

// Controllable canonical realisation of gain * N(s) / D(s), hidden behind a
// random similarity so that no algorithm can profit from the companion structure.
struct Siso {
  MatrixXd A;
  MatrixXd b;
  MatrixXd c;
};

Siso transfer_function(const std::vector<Complex>& poles, const std::vector<Complex>& zeros, double gain,
                       std::mt19937& rng) {
  const std::vector<double> den = polynomial_from_roots(poles);
  const std::vector<double> num = polynomial_from_roots(zeros);
  const Eigen::Index n = static_cast<Eigen::Index>(poles.size());
  MatrixXd A = MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) A(i, i + 1) = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) A(n - 1, j) = -den[static_cast<std::size_t>(j)];
  MatrixXd b = MatrixXd::Zero(n, 1);
  b(n - 1, 0) = 1.0;
  MatrixXd c = MatrixXd::Zero(1, n);
  for (std::size_t j = 0; j < num.size(); ++j) c(0, static_cast<Eigen::Index>(j)) = gain * num[j];
  const MatrixXd S = random_matrix(n, n, rng) + 3.0 * MatrixXd::Identity(n, n);
  const MatrixXd S_inv = S.inverse();
  return {S * A * S_inv, S * b, c * S_inv};
}

// Pairs every expected value with the nearest computed one not yet used, so
// that rounding in the real parts of a conjugate pair cannot swap the order.
void expect_same_values(std::vector<Complex> computed, const std::vector<Complex>& expected, double eps) {
  ASSERT_EQ(computed.size(), expected.size());
  for (const Complex& e : expected) {
    const auto nearest = std::min_element(computed.begin(), computed.end(), [&](const Complex& x, const Complex& y) {
      return std::abs(x - e) < std::abs(y - e);
    });
    EXPECT_LT(std::abs(*nearest - e), eps) << "expected " << e << ", nearest computed " << *nearest;
    computed.erase(nearest);
  }
}

MatrixXd columns(std::initializer_list<std::initializer_list<double>> cols) {
  const auto n = static_cast<Eigen::Index>(cols.begin()->size());
  MatrixXd M(n, static_cast<Eigen::Index>(cols.size()));
  Eigen::Index j = 0;
  for (const auto& col : cols) {
    Eigen::Index i = 0;
    for (double v : col) M(i++, j) = v;
    ++j;
  }
  return M;
}

bool same_subspace(const MatrixXd& U, const MatrixXd& W, double eps) {
  return U.cols() == W.cols() && contains_subspace(U, W, eps) && contains_subspace(W, U, eps);
}

// ---------------------------------------------------------------------------

TEST(NumericalRank, CountsSingularValuesAboveTheRelativeTolerance) {
  const Eigen::Vector3d diagonal(1.0, 1e-3, 1e-12);
  EXPECT_EQ(numerical_rank(diagonal.asDiagonal().toDenseMatrix(), 1e-9), 2);
  EXPECT_EQ(numerical_rank(diagonal.asDiagonal().toDenseMatrix(), 1e-15), 3);
  EXPECT_EQ(numerical_rank(MatrixXd::Zero(3, 2), 1e-9), 0);
  EXPECT_EQ(numerical_rank(MatrixXd(0, 3), 1e-9), 0);
  // Scaling the whole matrix does not change a relative decision.
  EXPECT_EQ(numerical_rank(1e8 * diagonal.asDiagonal().toDenseMatrix(), 1e-9), 2);
}

TEST(Subspaces, SumIntersectionPreimageImageAndComplement) {
  const MatrixXd e1 = columns({{1, 0, 0}}), e2 = columns({{0, 1, 0}}), e3 = columns({{0, 0, 1}});
  const MatrixXd plane12 = columns({{1, 0, 0}, {0, 1, 0}});
  const MatrixXd plane23 = columns({{0, 1, 0}, {0, 0, 1}});

  EXPECT_TRUE(same_subspace(subspace_intersection(plane12, plane23, tol), e2, 1e-12));
  EXPECT_TRUE(same_subspace(subspace_sum(e1, e3, tol), columns({{1, 0, 0}, {0, 0, 1}}), 1e-12));
  EXPECT_EQ(subspace_sum(plane12, plane23, tol).cols(), 3);
  EXPECT_EQ(subspace_intersection(e1, e3, tol).cols(), 0);

  // A projects onto e1: A^-1(span e2) = {x : x1 = 0}, A(R^3) = span e1.
  MatrixXd A = MatrixXd::Zero(3, 3);
  A(0, 0) = 5.0;
  EXPECT_TRUE(same_subspace(preimage(A, e2, tol), plane23, 1e-12));
  EXPECT_TRUE(same_subspace(image(A, MatrixXd::Identity(3, 3), tol), e1, 1e-12));
  EXPECT_EQ(image(A, plane23, tol).cols(), 0);

  EXPECT_TRUE(same_subspace(orthogonal_complement(plane12, tol), e3, 1e-12));
  EXPECT_EQ(orthogonal_complement(MatrixXd(3, 0), tol).cols(), 3);
  EXPECT_TRUE(contains_subspace(plane12, e1, tol));
  EXPECT_FALSE(contains_subspace(plane12, e3, tol));
}

TEST(Controllability, KalmanMatrixAndRank) {
  MatrixXd A(3, 3);
  A << 0, 1, 0, 0, 0, 1, -6, -11, -6;
  const MatrixXd B = columns({{0, 0, 1}});
  const MatrixXd K = controllability_matrix(A, B);
  ASSERT_EQ(K.rows(), 3);
  ASSERT_EQ(K.cols(), 3);
  EXPECT_TRUE(K.col(1).isApprox(A * B.col(0)));
  EXPECT_TRUE(K.col(2).isApprox(A * A * B.col(0)));
  EXPECT_EQ(controllability_rank(A, B, tol), 3);

  // Decoupled modes with the input missing one of them lose rank.
  const MatrixXd D = Eigen::Vector3d(-1.0, -2.0, -3.0).asDiagonal();
  EXPECT_EQ(controllability_rank(D, columns({{1, 1, 0}}), tol), 2);
  // Two equal inputs are no better than one; a non-square B with a second
  // independent column restores full rank.
  EXPECT_EQ(controllability_rank(D, columns({{1, 1, 0}, {1, 1, 0}}), tol), 2);
  EXPECT_EQ(controllability_rank(D, columns({{1, 1, 0}, {0, 0, 1}}), tol), 3);
  // Two independent modes with the same eigenvalue (A = I) cannot both be
  // steered by one input.
  EXPECT_EQ(controllability_rank(MatrixXd::Identity(2, 2), columns({{1, 1}}), tol), 1);
}

TEST(RelativeDegree, SisoOrderIsThePoleZeroExcess) {
  std::mt19937 rng(7);
  const Siso s = transfer_function({-1.0, -2.0, -3.0, -4.0, -5.0}, {-0.5, 2.0}, 3.0, rng);
  const RelativeDegree rd = relative_degree(s.A, s.b, s.c, tol);
  ASSERT_TRUE(rd.defined) << rd.reason;
  ASSERT_TRUE(rd.orders[0]);
  EXPECT_EQ(*rd.orders[0], 3);
  // c A^(r-1) b is the high-frequency gain.
  EXPECT_NEAR(rd.decoupling(0, 0), 3.0, 1e-9);
}

TEST(RelativeDegree, SingularDecouplingAndUnreachedOutputAreReported) {
  // Two outputs reached through the same input direction.
  MatrixXd A = MatrixXd::Zero(4, 4);
  A(0, 1) = 1.0;
  A(2, 3) = 1.0;
  MatrixXd B = MatrixXd::Zero(4, 2);
  B(1, 0) = B(1, 1) = 1.0;
  B(3, 0) = B(3, 1) = 2.0;
  MatrixXd C = MatrixXd::Zero(2, 4);
  C(0, 0) = C(1, 2) = 1.0;
  const RelativeDegree singular = relative_degree(A, B, C, tol);
  EXPECT_FALSE(singular.defined);
  EXPECT_EQ(singular.decoupling_rank, 1);
  EXPECT_NE(singular.reason.find("rank 1 < 2"), std::string::npos) << singular.reason;

  B.row(3).setZero();
  const RelativeDegree unreached = relative_degree(A, B, C, tol);
  EXPECT_FALSE(unreached.defined);
  EXPECT_TRUE(unreached.orders[0]);
  EXPECT_FALSE(unreached.orders[1]);
  EXPECT_NE(unreached.reason.find("output 2"), std::string::npos) << unreached.reason;
}

// A system built in canonical coordinates with known invariants and a known
// decoupling matrix, then moved to random coordinates x = S^-1 xbar.
struct Canonical {
  MatrixXd A, B, C, S, Ac, D;
};

Canonical hidden_canonical_system(std::mt19937& rng) {
  Canonical s;
  s.Ac = MatrixXd::Zero(4, 4);
  s.Ac(0, 1) = 1.0;
  s.Ac(2, 3) = 1.0;
  s.Ac.row(1) = random_matrix(1, 4, rng);
  s.Ac.row(3) = random_matrix(1, 4, rng);
  s.D = random_matrix(2, 2, rng) + 2.0 * MatrixXd::Identity(2, 2);
  MatrixXd Bc = MatrixXd::Zero(4, 2);
  Bc.row(1) = s.D.row(0);
  Bc.row(3) = s.D.row(1);
  s.S = random_matrix(4, 4, rng) + 3.0 * MatrixXd::Identity(4, 4);
  const MatrixXd S_inv = s.S.inverse();
  s.A = S_inv * s.Ac * s.S;
  s.B = S_inv * Bc;
  s.C = MatrixXd(2, 4);
  s.C.row(0) = s.S.row(0);
  s.C.row(1) = s.S.row(2);
  return s;
}

TEST(CanonicalForm, RecoversTheCoordinatesAndTheInvariants) {
  std::mt19937 rng(11);
  const Canonical s = hidden_canonical_system(rng);
  const CanonicalForm cf = canonical_form(s.A, s.B, s.C, tol);
  ASSERT_TRUE(cf.defined) << cf.reason;
  EXPECT_EQ(cf.orders, (std::vector<int>{2, 2}));
  EXPECT_LT((cf.T - s.S).norm(), 1e-10 * s.S.norm());
  EXPECT_LT((cf.A - s.Ac).norm(), 1e-9 * s.Ac.norm());
  EXPECT_LT((cf.decoupling - s.D).norm(), 1e-10 * s.D.norm());

  const auto alpha = controllability_invariants(cf);
  ASSERT_EQ(alpha.size(), 8u);
  for (const auto& a : alpha) {
    const int row = a.i == 1 ? 1 : 3;
    const int col = (a.j - 1) * 2 + a.k;
    EXPECT_NEAR(a.value, -s.Ac(row, col), 1e-9) << a.i << a.j << a.k;
  }
  EXPECT_EQ(alpha.front().i * 100 + alpha.front().j * 10 + alpha.front().k, 110);
  EXPECT_EQ(alpha.back().i * 100 + alpha.back().j * 10 + alpha.back().k, 221);
}

TEST(CanonicalForm, UndefinedWhenTheOrdersDoNotSumToN) {
  std::mt19937 rng(3);
  const MatrixXd A = random_matrix(4, 4, rng), B = random_matrix(4, 2, rng), C = random_matrix(2, 4, rng);
  const CanonicalForm cf = canonical_form(A, B, C, tol);
  EXPECT_FALSE(cf.defined);
  EXPECT_NE(cf.reason.find("sum to 2"), std::string::npos) << cf.reason;
  EXPECT_FALSE(feedback_linearise(cf, tol).defined);
}

TEST(FeedbackLinearisation, GivesChainsAndPlacesThePoles) {
  std::mt19937 rng(5);
  const Canonical s = hidden_canonical_system(rng);
  const FeedbackLinearisation fl = feedback_linearise(canonical_form(s.A, s.B, s.C, tol), tol);
  ASSERT_TRUE(fl.defined) << fl.reason;
  MatrixXd chains = MatrixXd::Zero(4, 4);
  chains(0, 1) = chains(2, 3) = 1.0;
  MatrixXd unit_inputs = MatrixXd::Zero(4, 2);
  unit_inputs(1, 0) = unit_inputs(3, 1) = 1.0;
  EXPECT_LT((fl.A - chains).norm(), 1e-9);
  EXPECT_LT((fl.B - unit_inputs).norm(), 1e-9);

  // v1 = -6 y1 - 5 y1', v2 = -2 y2 - 3 y2': poles -2, -3 and -1, -2.
  MatrixXd K = MatrixXd::Zero(2, 4);
  K << -6, -5, 0, 0, 0, 0, -2, -3;
  expect_same_values(sorted_eigenvalues(closed_loop_matrix(fl, K)), {-3.0, -2.0, -2.0, -1.0}, 1e-7);
}

TEST(FeedbackLinearisation, UndefinedForASingularDecouplingMatrix) {
  std::mt19937 rng(5);
  Canonical s = hidden_canonical_system(rng);
  // Make the second input column a multiple of the first in canonical coordinates.
  s.B.col(1) = 2.0 * s.B.col(0);
  const CanonicalForm cf = canonical_form(s.A, s.B, s.C, tol);
  ASSERT_TRUE(cf.defined) << cf.reason;
  const FeedbackLinearisation fl = feedback_linearise(cf, tol);
  EXPECT_FALSE(fl.defined);
  EXPECT_NE(fl.reason.find("singular"), std::string::npos) << fl.reason;
}

// ---------------------------------------------------------------------------
// V* and W*

TEST(InvariantSubspace, SisoZerosFromVStarAreTheNumeratorRoots) {
  std::mt19937 rng(42);
  struct Case {
    std::vector<Complex> poles, zeros;
  };
  const Case cases[] = {
      {{-1.0, -4.0, -5.0, 1.0, -6.0}, {-2.0, 3.0}},
      {{-1.0, -2.0, {-1.0, 2.0}, {-1.0, -2.0}, -7.0, 0.5}, {{-1.0, 2.0}, {-1.0, -2.0}, 4.0}},
      {{-1.0, -3.0, -2.0}, {-3.0}},  // pole-zero cancellation: the zero is still invariant
      {{-1.0, -2.0, -3.0, -4.0}, {}},
  };
  for (const Case& c : cases) {
    const Siso s = transfer_function(c.poles, c.zeros, 2.5, rng);
    const auto n = static_cast<Eigen::Index>(c.poles.size());
    const auto r = n - static_cast<Eigen::Index>(c.zeros.size());
    const MatrixXd V = largest_invariant_subspace(s.A, s.b, s.c, tol);
    EXPECT_EQ(V.cols(), n - r);
    // V* = ker [c; c A; ...; c A^(r-1)] for a SISO system of relative degree r.
    EXPECT_LT((output_derivative_rows(s.A, s.c, static_cast<int>(r)) * V).norm(), 1e-8);

    const InvariantZeros z = invariant_zeros(s.A, s.b, s.c, tol);
    ASSERT_TRUE(z.defined) << z.reason;
    expect_same_values(z.zeros, c.zeros, 1e-6);

    // The zero dynamics computed independently through T_cd has the same spectrum.
    const MatrixXd eta = zero_dynamics_rows(s.A, s.b, s.c, 0, tol);
    const ZeroDynamics zd = zero_dynamics(s.A, s.b, s.c, 0, eta, tol);
    ASSERT_TRUE(zd.defined) << zd.reason;
    EXPECT_EQ(zd.relative_degree, r);
    expect_same_values(sorted_eigenvalues(zd.P), c.zeros, 1e-6);
  }
}

TEST(InvariantSubspace, WithoutInputsItIsTheUnobservableSubspace) {
  std::mt19937 rng(9);
  // Observable part of dimension 2, unobservable part of dimension 3.
  MatrixXd A = MatrixXd::Zero(5, 5);
  A.topLeftCorner(2, 2) = random_matrix(2, 2, rng);
  A.bottomRightCorner(3, 3) = random_matrix(3, 3, rng);
  A.bottomLeftCorner(3, 2) = random_matrix(3, 2, rng);
  MatrixXd C = MatrixXd::Zero(1, 5);
  C.leftCols(2) = random_matrix(1, 2, rng);
  const MatrixXd S = random_matrix(5, 5, rng) + 3.0 * MatrixXd::Identity(5, 5);
  const MatrixXd A_s = S * A * S.inverse(), C_s = C * S.inverse();
  const MatrixXd V = largest_invariant_subspace(A_s, MatrixXd::Zero(5, 1), C_s, tol);
  MatrixXd observability(5, 5);
  RowVectorXd row = C_s;
  for (int k = 0; k < 5; ++k, row = row * A_s) observability.row(k) = row;
  const MatrixXd unobservable = kernel_basis(observability, 1e-9 * observability.norm());
  EXPECT_EQ(unobservable.cols(), 3);
  EXPECT_TRUE(same_subspace(V, unobservable, 1e-7));
  // With no output constraint the whole space is invariant.
  EXPECT_EQ(largest_invariant_subspace(A_s, MatrixXd::Zero(5, 1), MatrixXd::Zero(1, 5), tol).cols(), 5);
}

TEST(InvariantSubspace, RandomSystemsSatisfyTheDefiningInclusions) {
  struct Shape {
    Eigen::Index n, m, p, generic_dimension;
  };
  // Square systems have n - p invariant zeros; tall ones generically none.
  const Shape shapes[] = {{6, 2, 2, 4}, {6, 1, 1, 5}, {5, 3, 2, -1}, {6, 1, 2, 0}, {7, 2, 3, 0}};
  std::mt19937 rng(2024);
  for (const Shape& shape : shapes) {
    for (int trial = 0; trial < 5; ++trial) {
      const MatrixXd A = random_matrix(shape.n, shape.n, rng);
      const MatrixXd B = random_matrix(shape.n, shape.m, rng);
      const MatrixXd C = random_matrix(shape.p, shape.n, rng);
      const MatrixXd V = largest_invariant_subspace(A, B, C, tol);
      EXPECT_LT((C * V).norm(), 1e-8) << "V* in ker C";
      const MatrixXd V_plus_B = subspace_sum(V, range_basis(B, 1e-9 * B.norm()), tol);
      EXPECT_TRUE(contains_subspace(V_plus_B, A * V, 1e-8)) << "A V* in V* + Im B";
      if (shape.generic_dimension >= 0) EXPECT_EQ(V.cols(), shape.generic_dimension);

      const MatrixXd W = smallest_conditioned_invariant_subspace(A, B, C, tol);
      EXPECT_TRUE(contains_subspace(W, B, 1e-8)) << "Im B in W*";
      const MatrixXd W_in_ker_C = subspace_intersection(W, kernel_basis(C, 1e-9 * C.norm()), tol);
      EXPECT_TRUE(contains_subspace(W, A * W_in_ker_C, 1e-8)) << "A (W* & ker C) in W*";

      // Duality: W*(A, B, C) is the orthogonal complement of V*(A^T, C^T, B^T).
      const MatrixXd V_dual = largest_invariant_subspace(A.transpose(), C.transpose(), B.transpose(), tol);
      EXPECT_TRUE(same_subspace(W, orthogonal_complement(V_dual, tol), 1e-7));
    }
  }
}

TEST(ConditionedInvariantSubspace, SisoIsTheSpanOfTheFirstRMarkovDirections) {
  std::mt19937 rng(17);
  const Siso s = transfer_function({-1.0, -2.0, -3.0, -4.0, -5.0}, {-6.0, -7.0}, 1.0, rng);
  const MatrixXd W = smallest_conditioned_invariant_subspace(s.A, s.b, s.c, tol);
  MatrixXd krylov(5, 3);
  krylov << s.b, s.A * s.b, s.A * s.A * s.b;
  EXPECT_TRUE(same_subspace(W, range_basis(krylov, 1e-9 * krylov.norm()), 1e-8));
}

TEST(InvariantZeros, UndefinedWhenVStarMeetsImB) {
  MatrixXd A = MatrixXd::Identity(3, 3);
  const InvariantZeros z = invariant_zeros(A, columns({{1, 0, 0}}), MatrixXd::Zero(1, 3), tol);
  EXPECT_FALSE(z.defined);
  EXPECT_NE(z.reason.find("intersect"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Zero dynamics and Proposition 1

TEST(ZeroDynamics, DecompositionInTheGivenCoordinates) {
  std::mt19937 rng(8);
  const MatrixXd A = random_matrix(5, 5, rng), B = random_matrix(5, 2, rng);
  const RowVectorXd c = random_matrix(1, 5, rng);
  for (int input = 0; input < 2; ++input) {
    const MatrixXd eta = zero_dynamics_rows(A, B, c, input, tol);
    ASSERT_EQ(eta.rows(), 4);
    EXPECT_LT((eta * B.col(input)).norm(), 1e-12);
    const ZeroDynamics zd = zero_dynamics(A, B, c, input, eta, tol);
    ASSERT_TRUE(zd.defined) << zd.reason;
    EXPECT_EQ(zd.relative_degree, 1);
    EXPECT_EQ(zd.P.rows(), 4);
    EXPECT_EQ(zd.Q.cols(), 1);
    EXPECT_EQ(zd.R.cols(), 1);
    // eta' = P eta + R xi + Q u_other reproduces N x' for any x and inputs.
    const VectorXd x = random_matrix(5, 1, rng), u = random_matrix(2, 1, rng);
    const VectorXd coords = zd.T * x;
    const VectorXd eta_dot = zd.P * coords.tail(4) + zd.R * coords.head(1) + zd.Q * u(1 - input);
    EXPECT_LT((eta_dot - eta * (A * x + B * u)).norm(), 1e-9 * (1.0 + eta_dot.norm()));
    // The zeros of (A, b_p, c) from V* are the spectrum of P.
    const InvariantZeros z = invariant_zeros(A, B.col(input), c, tol);
    ASSERT_TRUE(z.defined) << z.reason;
    expect_same_values(sorted_eigenvalues(zd.P), z.zeros, 1e-7);
  }
}

TEST(ZeroDynamics, BadCoordinatesAreReportedNotUsed) {
  std::mt19937 rng(8);
  const MatrixXd A = random_matrix(4, 4, rng), B = random_matrix(4, 2, rng);
  const RowVectorXd c = random_matrix(1, 4, rng);
  const ZeroDynamics wrong_count = zero_dynamics(A, B, c, 0, MatrixXd::Identity(2, 4), tol);
  EXPECT_FALSE(wrong_count.defined);
  EXPECT_NE(wrong_count.reason.find("need 3 rows"), std::string::npos) << wrong_count.reason;
  const ZeroDynamics not_annihilating = zero_dynamics(A, B, c, 0, MatrixXd::Identity(3, 4), tol);
  EXPECT_FALSE(not_annihilating.defined);
  EXPECT_NE(not_annihilating.reason.find("annihilate"), std::string::npos) << not_annihilating.reason;
  const ZeroDynamics no_degree = zero_dynamics(A, B, RowVectorXd::Zero(4), 1, MatrixXd::Identity(4, 4), tol);
  EXPECT_FALSE(no_degree.defined);
  EXPECT_EQ(no_degree.relative_degree, 0);
}

TEST(Proposition1, ControllableWithoutTheSwitchingOutput) {
  MatrixXd P(2, 2);
  P << 1, 1, 0, 1;
  const Proposition1Verdict v = proposition1(P, columns({{0, 1}}), columns({{1, 0}}), tol);
  EXPECT_TRUE(v.pq_controllable);
  EXPECT_TRUE(v.holds);
  EXPECT_FALSE(v.condition2.has_value());
  EXPECT_EQ(v.reachable_dimension, 2);
}

TEST(Proposition1, OscillatingUnreachablePartIsControllableWithPositiveSwitchingOutput) {
  MatrixXd P = MatrixXd::Zero(3, 3);
  P(0, 0) = -1.0;
  P(1, 2) = 2.0;
  P(2, 1) = -2.0;  // eigenvalues +-2i in the part Q cannot reach
  const Proposition1Verdict v = proposition1(P, columns({{1, 0, 0}}), columns({{0, 0, 1}}), tol);
  EXPECT_FALSE(v.pq_controllable);
  EXPECT_EQ(v.reachable_dimension, 1);
  EXPECT_TRUE(v.condition1);
  ASSERT_TRUE(v.condition2);
  EXPECT_TRUE(*v.condition2);
  EXPECT_TRUE(v.holds);
  expect_same_values(v.p22_eigenvalues, {{0.0, 2.0}, {0.0, -2.0}}, 1e-12);
}

TEST(Proposition1, RealEigenvalueOrMissingDirectionFails) {
  const MatrixXd P = Eigen::Vector2d(1.0, 2.0).asDiagonal();
  const MatrixXd Q = columns({{1, 0}});
  const Proposition1Verdict real = proposition1(P, Q, columns({{1, 1}}), tol);
  EXPECT_TRUE(real.condition1);
  ASSERT_TRUE(real.condition2);
  EXPECT_FALSE(*real.condition2);
  EXPECT_FALSE(real.holds);
  EXPECT_NE(real.reason.find("condition 2 fails"), std::string::npos) << real.reason;

  const Proposition1Verdict missing = proposition1(P, Q, columns({{1, 0}}), tol);
  EXPECT_FALSE(missing.condition1);
  EXPECT_FALSE(missing.holds);
  EXPECT_NE(missing.reason.find("condition 1 fails"), std::string::npos) << missing.reason;

  // A single-input system: only y_s acts.
  const Proposition1Verdict only_ys = proposition1(P, MatrixXd(2, 0), columns({{1, 1}}), tol);
  EXPECT_EQ(only_ys.reachable_dimension, 0);
  EXPECT_FALSE(only_ys.holds);
}

// ---------------------------------------------------------------------------

TEST(Discretisation, ForwardDifferenceWithADelayedOutputState) {
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(0, 1) = 1.0;
  const MatrixXd B = columns({{0, 1}});
  RowVectorXd c(2);
  c << 1.0, 0.0;
  const DiscreteSystem d = discretise_with_delayed_state(A, B, c, 0, -1.0, 0.1);
  MatrixXd Ad(3, 3), Bd(3, 1), Cd(1, 3);
  Ad << 1, 0.1, 0, 0, 1, 0, 1, 0, 0;
  Bd << 0, 0.1, 0;
  Cd << 1, 0, -1;
  EXPECT_EQ(d.A, Ad);
  EXPECT_EQ(d.B, Bd);
  EXPECT_EQ(d.C, Cd);
  EXPECT_DOUBLE_EQ(d.T, 0.1);
  EXPECT_THROW(discretise_with_delayed_state(A, B, c, 0, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(discretise_with_delayed_state(A, B, c, 2, -1.0, 0.1), std::invalid_argument);
}

}  // namespace
