#pragma once
/// Characteristic roots of linear delay-differential equations with discrete
/// delays, x'(t) = A0 x(t) + sum_k A_k x(t - tau_k): spectral discretisation of
/// the infinitesimal generator by Chebyshev collocation (Breda, Maset and
/// Vermiglio, SIAM J. Sci. Comput. 27, 2005), each root refined by Newton's method
/// on the characteristic equation (docs/analysis.md, "Planing with a delay").

#include <Eigen/Core>

#include <complex>
#include <vector>

namespace supercav {

/// x'(t) = A0 x(t) + sum_k A_k[k] x(t - delays[k]), every delay >= 0, n x n matrices.
struct DelaySystem {
  Eigen::MatrixXd A0;
  std::vector<Eigen::MatrixXd> A;
  std::vector<double> delays;  ///< s
};

/// Characteristic matrix Delta(s) = s I - A0 - sum_k A_k e^(-s tau_k); the roots are
/// the s with det Delta(s) = 0.
Eigen::MatrixXcd characteristic_matrix(const DelaySystem& system, std::complex<double> s);

/// The generator's discretisation on the N + 1 Chebyshev extremal points
/// theta_j = tau_max (cos(j pi / N) - 1) / 2 of [-tau_max, 0] (theta_0 = 0): a
/// function phi on [-tau_max, 0] is its values at the nodes; block rows 1..N are
/// the collocated derivative (2/tau_max) (D_N kron I_n), D_N the Chebyshev
/// differentiation matrix, and block row 0 is the equation itself,
/// A0 phi(0) + sum_k A_k phi(-tau_k), phi(-tau_k) by barycentric Lagrange
/// interpolation. n (N + 1) square; without a positive delay, A0 itself.
/// Throws std::invalid_argument for N < 2, a negative delay or mismatched sizes.
Eigen::MatrixXd discretised_generator(const DelaySystem& system, int N);

/// A root of det Delta(s) = 0 refined by Newton's method,
/// s <- s - 1 / tr(Delta(s)^-1 Delta'(s)),  Delta'(s) = I + sum_k tau_k A_k e^(-s tau_k),
/// until the step is below 1e-13 (1 + |s|) or for 50 steps; converged when the last
/// step is below 1e-8 (1 + |s|) (a multiple root, where Newton is linear, stalls
/// near the square root of the rounding error).
struct RefinedRoot {
  std::complex<double> root;
  bool converged = false;
  double correction = 0.0;  ///< |refined - start|
};
RefinedRoot newton_root(const DelaySystem& system, std::complex<double> start);

/// The rightmost characteristic roots: the eigenvalues of discretised_generator(N)
/// by real part, each refined by newton_root, kept when Newton converges within
/// 1e-2 (1 + |s|) of the eigenvalue (a discretisation eigenvalue that is not yet
/// a root moves further), duplicates merged; the first `count` by decreasing real
/// part (then increasing imaginary part).
std::vector<std::complex<double>> rightmost_roots(const DelaySystem& system, int count, int N = 32);

/// The largest real part over rightmost_roots(system, 1, N).
double delay_spectral_abscissa(const DelaySystem& system, int N = 32);

}  // namespace supercav
