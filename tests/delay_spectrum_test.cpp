#include "supercav/delay_spectrum.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace supercav;
using Complex = std::complex<double>;
using Eigen::MatrixXd;

DelaySystem scalar(double a, double b, double tau) {
  return {MatrixXd::Constant(1, 1, a), {MatrixXd::Constant(1, 1, b)}, {tau}};
}

void expect_root(const Complex& computed, const Complex& expected, double tol) {
  EXPECT_NEAR(computed.real(), expected.real(), tol) << computed << " vs " << expected;
  EXPECT_NEAR(computed.imag(), expected.imag(), tol) << computed << " vs " << expected;
}

// x'(t) = -x(t - 1): s + e^-s = 0, s = W_k(-1) (Lambert W, values from scipy.special.lambertw).
TEST(DelaySpectrum, PureDelayHasTheLambertRoots) {
  const auto roots = rightmost_roots(scalar(0.0, -1.0, 1.0), 6);
  ASSERT_EQ(roots.size(), 6u);
  expect_root(roots[0], {-0.3181315052047642, -1.3372357014306893}, 1e-12);
  expect_root(roots[1], {-0.3181315052047642, 1.3372357014306893}, 1e-12);
  expect_root(roots[2], {-2.062277729598284, -7.588631178472513}, 1e-10);
  expect_root(roots[3], {-2.062277729598284, 7.588631178472513}, 1e-10);
  expect_root(roots[5], {-2.6531919740386973, 13.949208334533214}, 1e-9);
}

// x' = a x + b x(t - tau): s = a + W_0(b tau e^(-a tau)) / tau.
TEST(DelaySpectrum, ScalarEquationWithAnUndelayedTermHasTheLambertRoot) {
  const auto roots = rightmost_roots(scalar(-1.0, -2.0, 1.0), 2);
  ASSERT_EQ(roots.size(), 2u);
  expect_root(roots[1], {-0.09248432229146653, 1.9972826910394639}, 1e-12);
}

// For b < -|a| the equation is stable exactly for tau < acos(-a/b) / sqrt(b^2 - a^2),
// where a pair crosses the imaginary axis at +-i sqrt(b^2 - a^2).
TEST(DelaySpectrum, StabilityBoundaryOfTheScalarEquationIsTheClosedForm) {
  for (const auto& [a, b] : {std::pair{-1.0, -2.0}, std::pair{0.5, -3.0}, std::pair{-2.0, -2.5}}) {
    const double critical = std::acos(-a / b) / std::sqrt(b * b - a * a);
    EXPECT_LT(delay_spectral_abscissa(scalar(a, b, critical * (1.0 - 1e-6))), 0.0) << a << " " << b;
    EXPECT_GT(delay_spectral_abscissa(scalar(a, b, critical * (1.0 + 1e-6))), 0.0) << a << " " << b;
    const auto roots = rightmost_roots(scalar(a, b, critical), 2);
    EXPECT_NEAR(roots[0].real(), 0.0, 1e-10);
    EXPECT_NEAR(std::abs(roots[0].imag()), std::sqrt(b * b - a * a), 1e-10);
  }
}

// For |b| <= -a (a < 0) the equation is stable for every delay.
TEST(DelaySpectrum, DelayIndependentStabilityWhenTheUndelayedTermDominates) {
  for (double tau : {0.1, 1.0, 10.0}) EXPECT_LT(delay_spectral_abscissa(scalar(-2.0, 1.5, tau), 48), 0.0) << tau;
}

// Two delays on decoupled states: x1' = -x1(t - 1), x2' = -2 x2(t - 0.5), whose
// roots are W(-1) and 2 W(-1). An odd N puts theta = -0.5 between nodes, so the
// interpolation row is used.
TEST(DelaySpectrum, TwoDelaysOnDecoupledStatesGiveBothSpectra) {
  MatrixXd A1 = MatrixXd::Zero(2, 2), A2 = MatrixXd::Zero(2, 2);
  A1(0, 0) = -1.0;
  A2(1, 1) = -2.0;
  const DelaySystem system{MatrixXd::Zero(2, 2), {A1, A2}, {1.0, 0.5}};
  const Complex w0(-0.3181315052047642, 1.3372357014306893);
  for (int N : {33, 40}) {
    const auto roots = rightmost_roots(system, 4, N);
    ASSERT_EQ(roots.size(), 4u);
    expect_root(roots[1], w0, 1e-12);
    expect_root(roots[3], 2.0 * w0, 1e-12);
  }
}

TEST(DelaySpectrum, SplittingOneDelayIntoTwoTermsChangesNothing) {
  const DelaySystem split{MatrixXd::Zero(1, 1), {MatrixXd::Constant(1, 1, -0.3), MatrixXd::Constant(1, 1, -0.7)},
                          {1.0, 1.0}};
  expect_root(rightmost_roots(split, 2)[1], {-0.3181315052047642, 1.3372357014306893}, 1e-12);
}

TEST(DelaySpectrum, ZeroDelaysGiveTheOrdinaryEigenvalues) {
  MatrixXd A0(2, 2), A1(2, 2);
  A0 << -1, 2, 0, -3;
  A1 << 0.5, 0, 1, -1;
  const DelaySystem system{A0, {A1}, {0.0}};
  const auto roots = rightmost_roots(system, 2);
  const Eigen::VectorXcd expected = Eigen::EigenSolver<MatrixXd>(A0 + A1).eigenvalues();
  ASSERT_EQ(roots.size(), 2u);
  for (const Complex& r : roots) {
    EXPECT_LT(std::min(std::abs(r - expected(0)), std::abs(r - expected(1))), 1e-12) << r;
  }
}

// Spectral accuracy: the unrefined rightmost eigenvalue of the discretised generator
// approaches the root fast as N grows.
TEST(DelaySpectrum, DiscretisedGeneratorConvergesSpectrally) {
  const Complex root(-0.3181315052047642, 1.3372357014306893);
  double previous = 1e300;
  for (int N : {2, 4, 6, 8}) {
    const Eigen::VectorXcd z = Eigen::EigenSolver<MatrixXd>(discretised_generator(scalar(0.0, -1.0, 1.0), N)).eigenvalues();
    double error = 1e300;
    for (Eigen::Index i = 0; i < z.size(); ++i) error = std::min(error, std::abs(z(i) - root));
    EXPECT_LT(error, 0.05 * previous) << N;
    previous = error;
  }
  EXPECT_LT(previous, 1e-6);
}

TEST(DelaySpectrum, NewtonRefinesAPerturbedRoot) {
  const RefinedRoot r = newton_root(scalar(0.0, -1.0, 1.0), {-0.2, 1.2});
  EXPECT_TRUE(r.converged);
  expect_root(r.root, {-0.3181315052047642, 1.3372357014306893}, 1e-13);
}

TEST(DelaySpectrum, BadSystemsThrow) {
  EXPECT_THROW(discretised_generator(scalar(0.0, -1.0, -1.0), 10), std::invalid_argument);
  EXPECT_THROW(discretised_generator(scalar(0.0, -1.0, 1.0), 1), std::invalid_argument);
  const DelaySystem mismatched{MatrixXd::Zero(2, 2), {MatrixXd::Zero(1, 1)}, {1.0}};
  EXPECT_THROW(discretised_generator(mismatched, 10), std::invalid_argument);
}

}  // namespace
