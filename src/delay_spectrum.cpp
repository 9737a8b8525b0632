#include "supercav/delay_spectrum.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace supercav {

namespace {

using Complex = std::complex<double>;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

void check(const DelaySystem& system) {
  const Eigen::Index n = system.A0.rows();
  if (system.A0.cols() != n || system.A.size() != system.delays.size()) {
    throw std::invalid_argument("DelaySystem: A0 must be square with one matrix per delay");
  }
  for (std::size_t k = 0; k < system.A.size(); ++k) {
    if (system.A[k].rows() != n || system.A[k].cols() != n) {
      throw std::invalid_argument(fmt::format("DelaySystem: A[{}] is not {} x {}", k, n, n));
    }
    if (!(system.delays[k] >= 0.0)) {
      throw std::invalid_argument(fmt::format("DelaySystem: delay {} is {}, not >= 0", k, system.delays[k]));
    }
  }
}

// Barycentric Lagrange basis on the Chebyshev extremal points x_j = cos(j pi / N)
// at x: weights (-1)^j, halved at both ends (Berrut and Trefethen 2004).
VectorXd lagrange_basis(const VectorXd& nodes, double x) {
  const Eigen::Index count = nodes.size();
  VectorXd weights(count);
  for (Eigen::Index j = 0; j < count; ++j) {
    weights(j) = (j % 2 == 0 ? 1.0 : -1.0) * (j == 0 || j == count - 1 ? 0.5 : 1.0);
  }
  VectorXd basis = VectorXd::Zero(count);
  for (Eigen::Index j = 0; j < count; ++j) {
    if (x == nodes(j)) {
      basis(j) = 1.0;
      return basis;
    }
  }
  double total = 0.0;
  for (Eigen::Index j = 0; j < count; ++j) {
    basis(j) = weights(j) / (x - nodes(j));
    total += basis(j);
  }
  return basis / total;
}

// Chebyshev differentiation matrix on x_j = cos(j pi / N) (Trefethen, Spectral
// Methods in MATLAB, cheb.m), diagonal by negative row sums.
MatrixXd chebyshev_differentiation(const VectorXd& x) {
  const Eigen::Index count = x.size(), N = count - 1;
  MatrixXd D = MatrixXd::Zero(count, count);
  const auto c = [&](Eigen::Index i) { return (i == 0 || i == N ? 2.0 : 1.0) * (i % 2 == 0 ? 1.0 : -1.0); };
  for (Eigen::Index i = 0; i < count; ++i) {
    for (Eigen::Index j = 0; j < count; ++j) {
      if (i != j) D(i, j) = c(i) / c(j) / (x(i) - x(j));
    }
    D(i, i) = -D.row(i).sum();
  }
  return D;
}

bool before(const Complex& a, const Complex& b) {
  return a.real() != b.real() ? a.real() > b.real() : a.imag() < b.imag();
}

}  // namespace

MatrixXcd characteristic_matrix(const DelaySystem& system, Complex s) {
  const Eigen::Index n = system.A0.rows();
  MatrixXcd M = s * MatrixXcd::Identity(n, n) - system.A0.cast<Complex>();
  for (std::size_t k = 0; k < system.A.size(); ++k) M -= std::exp(-s * system.delays[k]) * system.A[k].cast<Complex>();
  return M;
}

MatrixXd discretised_generator(const DelaySystem& system, int N) {
  check(system);
  if (N < 2) throw std::invalid_argument(fmt::format("discretised_generator: N = {} < 2", N));
  const Eigen::Index n = system.A0.rows();
  const double tau_max = system.delays.empty() ? 0.0 : *std::max_element(system.delays.begin(), system.delays.end());
  if (tau_max == 0.0) {
    MatrixXd A = system.A0;
    for (const MatrixXd& Ak : system.A) A += Ak;
    return A;
  }
  VectorXd x(N + 1);
  for (int j = 0; j <= N; ++j) x(j) = std::cos(j * std::numbers::pi / N);
  const MatrixXd D = chebyshev_differentiation(x) * (2.0 / tau_max);
  MatrixXd G = MatrixXd::Zero(n * (N + 1), n * (N + 1));
  for (int i = 1; i <= N; ++i) {
    for (int j = 0; j <= N; ++j) G.block(i * n, j * n, n, n) = D(i, j) * MatrixXd::Identity(n, n);
  }
  G.topLeftCorner(n, n) = system.A0;
  for (std::size_t k = 0; k < system.A.size(); ++k) {
    // theta = -tau_k in the node variable x = 1 + 2 theta / tau_max.
    const VectorXd basis = lagrange_basis(x, 1.0 - 2.0 * system.delays[k] / tau_max);
    for (int j = 0; j <= N; ++j) {
      if (basis(j) != 0.0) G.block(0, j * n, n, n) += basis(j) * system.A[k];
    }
  }
  return G;
}

RefinedRoot newton_root(const DelaySystem& system, Complex start) {
  const Eigen::Index n = system.A0.rows();
  RefinedRoot result{start, false, 0.0};
  Complex s = start;
  double last_step = 1e300;
  for (int iteration = 0; iteration < 50; ++iteration) {
    MatrixXcd derivative = MatrixXcd::Identity(n, n);
    for (std::size_t k = 0; k < system.A.size(); ++k) {
      derivative += system.delays[k] * std::exp(-s * system.delays[k]) * system.A[k].cast<Complex>();
    }
    const Complex trace = characteristic_matrix(system, s).partialPivLu().solve(derivative).trace();
    const Complex step = 1.0 / trace;
    s -= step;
    last_step = std::abs(step);
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return result;
    if (last_step <= 1e-13 * (1.0 + std::abs(s))) break;
  }
  // At a multiple root Newton converges linearly and stalls near sqrt(eps).
  result.converged = last_step <= 1e-8 * (1.0 + std::abs(s));
  result.root = s;
  result.correction = std::abs(s - start);
  return result;
}

std::vector<Complex> rightmost_roots(const DelaySystem& system, int count, int N) {
  const Eigen::VectorXcd eigenvalues = Eigen::EigenSolver<MatrixXd>(discretised_generator(system, N), false).eigenvalues();
  std::vector<Complex> candidates(eigenvalues.data(), eigenvalues.data() + eigenvalues.size());
  std::sort(candidates.begin(), candidates.end(), before);
  std::vector<Complex> roots;
  for (const Complex& candidate : candidates) {
    if (static_cast<int>(roots.size()) >= 3 * count + 4) break;  // enough to sort the rightmost
    const RefinedRoot refined = newton_root(system, candidate);
    if (!refined.converged || refined.correction > 1e-2 * (1.0 + std::abs(candidate))) continue;
    const bool seen = std::any_of(roots.begin(), roots.end(), [&](const Complex& r) {
      return std::abs(r - refined.root) <= 1e-8 * (1.0 + std::abs(r));
    });
    if (!seen) roots.push_back(refined.root);
  }
  std::sort(roots.begin(), roots.end(), before);
  if (static_cast<int>(roots.size()) > count) roots.resize(count);
  return roots;
}

double delay_spectral_abscissa(const DelaySystem& system, int N) {
  const auto roots = rightmost_roots(system, 1, N);
  if (roots.empty()) throw std::runtime_error("delay_spectral_abscissa: no characteristic root converged");
  return roots.front().real();
}

}  // namespace supercav
