#include "supercav/linear_systems.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace supercav {

namespace {

// Rank decisions on rows of very different scale (c z against c A z, say) would
// otherwise be dominated by the largest row.
MatrixXd row_normalised(const MatrixXd& M) {
  MatrixXd out = M;
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    const double norm = out.row(i).norm();
    if (norm > 0.0) out.row(i) /= norm;
  }
  return out;
}

MatrixXd stack_rows(const MatrixXd& top, const MatrixXd& bottom) {
  MatrixXd out(top.rows() + bottom.rows(), std::max(top.cols(), bottom.cols()));
  out << top, bottom;
  return out;
}

MatrixXd without_column(const MatrixXd& M, Eigen::Index column) {
  MatrixXd out(M.rows(), M.cols() - 1);
  out << M.leftCols(column), M.rightCols(M.cols() - column - 1);
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------
// Subspaces

double spectral_norm(const MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::JacobiSVD<MatrixXd>(M).singularValues()(0);
}

int numerical_rank(const MatrixXd& M, double tol) {
  if (M.size() == 0) return 0;
  const VectorXd sigma = Eigen::JacobiSVD<MatrixXd>(M).singularValues();
  const double threshold = tol * sigma(0);
  return static_cast<int>((sigma.array() > threshold).count());
}

MatrixXd range_basis(const MatrixXd& M, double threshold) {
  if (M.size() == 0) return MatrixXd(M.rows(), 0);
  const Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeThinU);
  const auto rank = (svd.singularValues().array() > threshold).count();
  return svd.matrixU().leftCols(rank);
}

MatrixXd kernel_basis(const MatrixXd& M, double threshold) {
  const Eigen::Index n = M.cols();
  if (M.rows() == 0) return MatrixXd::Identity(n, n);
  if (n == 0) return MatrixXd(0, 0);
  const Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeFullV);
  const auto rank = (svd.singularValues().array() > threshold).count();
  return svd.matrixV().rightCols(n - rank);
}

MatrixXd subspace_sum(const MatrixXd& U, const MatrixXd& W, double tol) {
  MatrixXd both(U.rows(), U.cols() + W.cols());
  both << U, W;
  return range_basis(both, tol);
}

MatrixXd subspace_intersection(const MatrixXd& U, const MatrixXd& W, double tol) {
  if (U.cols() == 0 || W.cols() == 0) return MatrixXd(U.rows(), 0);
  MatrixXd both(U.rows(), U.cols() + W.cols());
  both << U, -W;
  const MatrixXd coefficients = kernel_basis(both, tol);
  return range_basis(U * coefficients.topRows(U.cols()), tol);
}

MatrixXd preimage(const MatrixXd& A, const MatrixXd& S, double tol) {
  const MatrixXd leaves_S = MatrixXd::Identity(A.rows(), A.rows()) - S * S.transpose();
  return kernel_basis(leaves_S * A, tol * spectral_norm(A));
}

MatrixXd image(const MatrixXd& A, const MatrixXd& S, double tol) {
  if (S.cols() == 0) return MatrixXd(A.rows(), 0);
  return range_basis(A * S, tol * spectral_norm(A));
}

MatrixXd orthogonal_complement(const MatrixXd& U, double tol) {
  if (U.cols() == 0) return MatrixXd::Identity(U.rows(), U.rows());
  return kernel_basis(U.transpose(), tol);
}

bool contains_subspace(const MatrixXd& U, const MatrixXd& W, double tol) {
  if (W.cols() == 0) return true;
  const MatrixXd residual = U.cols() == 0 ? W : MatrixXd(W - U * (U.transpose() * W));
  return spectral_norm(residual) <= tol * spectral_norm(W);
}

std::vector<std::complex<double>> sorted_eigenvalues(const MatrixXd& A) {
  if (A.size() == 0) return {};
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  std::vector<std::complex<double>> out(lambda.data(), lambda.data() + lambda.size());
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return out;
}

// ---------------------------------------------------------------------------
// Controllability

MatrixXd controllability_matrix(const MatrixXd& A, const MatrixXd& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd K(n, n * m);
  MatrixXd block = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    K.middleCols(k * m, m) = block;
    block = A * block;
  }
  return K;
}

int controllability_rank(const MatrixXd& A, const MatrixXd& B, double tol) {
  const double scale = std::max(1.0, spectral_norm(A));
  return numerical_rank(controllability_matrix(A / scale, B), tol);
}

// ---------------------------------------------------------------------------
// Relative degree and canonical coordinates

RelativeDegree relative_degree_search(int outputs, int inputs, int n,
                                      const std::function<RowVectorXd(int, int)>& markov,
                                      const std::function<double(int, int)>& threshold, double tol) {
  RelativeDegree rd;
  rd.orders.assign(static_cast<std::size_t>(outputs), std::nullopt);
  rd.decoupling = MatrixXd::Zero(outputs, inputs);
  for (int i = 0; i < outputs; ++i) {
    for (int k = 0; k < n; ++k) {
      const RowVectorXd row = markov(i, k);
      if (row.norm() > threshold(i, k)) {
        rd.orders[static_cast<std::size_t>(i)] = k + 1;
        rd.decoupling.row(i) = row;
        break;
      }
    }
  }
  rd.decoupling_rank = numerical_rank(row_normalised(rd.decoupling), tol);
  for (int i = 0; i < outputs; ++i) {
    if (!rd.orders[static_cast<std::size_t>(i)]) {
      rd.reason = fmt::format("output {}: the inputs never reach it (every product up to order {} is zero)", i + 1,
                              n - 1);
      return rd;
    }
  }
  if (rd.decoupling_rank < outputs) {
    rd.reason = fmt::format("the decoupling matrix has rank {} < {} (singular at tolerance {:g})", rd.decoupling_rank,
                            outputs, tol);
    return rd;
  }
  rd.defined = true;
  return rd;
}

RelativeDegree relative_degree(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol) {
  const double norm_A = spectral_norm(A), norm_B = spectral_norm(B);
  // c_i A^k for every i and k, so that each Markov row costs one product.
  std::vector<MatrixXd> powers{C};
  for (Eigen::Index k = 1; k < A.rows(); ++k) powers.push_back(powers.back() * A);
  return relative_degree_search(
      static_cast<int>(C.rows()), static_cast<int>(B.cols()), static_cast<int>(A.rows()),
      [&](int i, int k) -> RowVectorXd { return powers[static_cast<std::size_t>(k)].row(i) * B; },
      [&](int i, int k) { return tol * C.row(i).norm() * std::pow(norm_A, k) * norm_B; }, tol);
}

MatrixXd output_derivative_rows(const MatrixXd& A, const RowVectorXd& c, int count) {
  MatrixXd rows(count, A.cols());
  RowVectorXd row = c;
  for (int k = 0; k < count; ++k) {
    rows.row(k) = row;
    row = row * A;
  }
  return rows;
}

CanonicalForm canonical_form(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol) {
  const Eigen::Index n = A.rows();
  const RelativeDegree rd = relative_degree(A, B, C, tol);
  CanonicalForm cf;
  cf.decoupling = rd.decoupling;
  int total = 0;
  for (std::size_t i = 0; i < rd.orders.size(); ++i) {
    if (!rd.orders[i]) {
      cf.reason = fmt::format("the relative degree of output {} does not exist ({})", i + 1, rd.reason);
      return cf;
    }
    cf.orders.push_back(*rd.orders[i]);
    total += *rd.orders[i];
  }
  if (total != n) {
    cf.reason = fmt::format("the relative degrees sum to {}, not to n = {}: the outputs and their derivatives "
                            "do not give a full set of coordinates (a zero dynamics of dimension {} remains)",
                            total, n, n - total);
    return cf;
  }
  cf.T = MatrixXd(n, n);
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < cf.orders.size(); ++i) {
    cf.T.middleRows(row, cf.orders[i]) = output_derivative_rows(A, C.row(static_cast<Eigen::Index>(i)), cf.orders[i]);
    row += cf.orders[i];
  }
  const int rank = numerical_rank(row_normalised(cf.T), tol);
  if (rank < n) {
    cf.reason = fmt::format("T_c = [c_i A^k] has rank {} < {}: the output derivatives are dependent", rank, n);
    return cf;
  }
  cf.A = cf.T * A * cf.T.inverse();
  cf.B = cf.T * B;
  cf.defined = true;
  return cf;
}

std::vector<ControllabilityInvariant> controllability_invariants(const CanonicalForm& canonical) {
  std::vector<ControllabilityInvariant> out;
  if (!canonical.defined) return out;
  std::vector<int> chain_start{0};
  for (int r : canonical.orders) chain_start.push_back(chain_start.back() + r);
  for (std::size_t i = 0; i < canonical.orders.size(); ++i) {
    const int end_row = chain_start[i + 1] - 1;
    for (std::size_t j = 0; j < canonical.orders.size(); ++j) {
      for (int k = 0; k < canonical.orders[j]; ++k) {
        out.push_back({static_cast<int>(i + 1), static_cast<int>(j + 1), k,
                       // 0 - a rather than -a: a zero entry gives +0, not -0.
                       0.0 - canonical.A(end_row, chain_start[j] + k)});
      }
    }
  }
  return out;
}

FeedbackLinearisation feedback_linearise(const CanonicalForm& canonical, double tol) {
  FeedbackLinearisation fl;
  if (!canonical.defined) {
    fl.reason = fmt::format("no canonical form: {}", canonical.reason);
    return fl;
  }
  const MatrixXd& D = canonical.decoupling;
  if (D.rows() != D.cols()) {
    fl.reason = fmt::format("the decoupling matrix is {} x {}, not square: it cannot be inverted", D.rows(), D.cols());
    return fl;
  }
  const int rank = numerical_rank(row_normalised(D), tol);
  if (rank < D.rows()) {
    fl.reason = fmt::format("the decoupling matrix CAB is singular (rank {} < {} at tolerance {:g}): "
                            "the inputs cannot set every output's highest derivative independently",
                            rank, D.rows(), tol);
    return fl;
  }
  MatrixXd chain_ends(D.rows(), canonical.A.cols());
  int row = -1;
  for (std::size_t i = 0; i < canonical.orders.size(); ++i) {
    row += canonical.orders[i];
    chain_ends.row(static_cast<Eigen::Index>(i)) = canonical.A.row(row);
  }
  fl.D_inverse = D.inverse();
  fl.F = fl.D_inverse * chain_ends;
  fl.A = canonical.A - canonical.B * fl.F;
  fl.B = canonical.B * fl.D_inverse;
  fl.defined = true;
  return fl;
}

MatrixXd closed_loop_matrix(const FeedbackLinearisation& linearised, const MatrixXd& K) {
  return linearised.A + linearised.B * K;
}

// ---------------------------------------------------------------------------
// Invariant subspaces

MatrixXd largest_invariant_subspace(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol) {
  const MatrixXd ker_C = kernel_basis(C, tol * spectral_norm(C));
  const MatrixXd im_B = range_basis(B, tol * spectral_norm(B));
  MatrixXd V = ker_C;
  // The sequence is nested and falls by at least one dimension per step until it
  // stops, so n + 1 steps always suffice.
  for (Eigen::Index step = 0; step <= A.rows(); ++step) {
    MatrixXd next = subspace_intersection(ker_C, preimage(A, subspace_sum(V, im_B, tol), tol), tol);
    if (next.cols() == V.cols()) return next;
    V = std::move(next);
  }
  return V;
}

MatrixXd smallest_conditioned_invariant_subspace(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C,
                                                 double tol) {
  const MatrixXd ker_C = kernel_basis(C, tol * spectral_norm(C));
  const MatrixXd im_B = range_basis(B, tol * spectral_norm(B));
  MatrixXd W = im_B;
  for (Eigen::Index step = 0; step <= A.rows(); ++step) {
    MatrixXd next = subspace_sum(im_B, image(A, subspace_intersection(W, ker_C, tol), tol), tol);
    if (next.cols() == W.cols()) return next;
    W = std::move(next);
  }
  return W;
}

InvariantZeros invariant_zeros(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol) {
  InvariantZeros out;
  const MatrixXd V = largest_invariant_subspace(A, B, C, tol);
  const MatrixXd im_B = range_basis(B, tol * spectral_norm(B));
  MatrixXd basis(A.rows(), V.cols() + im_B.cols());
  basis << V, im_B;
  if (numerical_rank(basis, tol) < basis.cols()) {
    out.reason = "V* and Im B intersect: the restriction of A + B F to V* depends on the friend F";
    return out;
  }
  if (V.cols() == 0) {
    out.defined = true;
    return out;
  }
  const MatrixXd solution = basis.colPivHouseholderQr().solve(A * V);
  out.zeros = sorted_eigenvalues(solution.topRows(V.cols()));
  out.defined = true;
  return out;
}

// ---------------------------------------------------------------------------
// Zero dynamics

MatrixXd zero_dynamics_rows(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c, int input, double tol) {
  const Eigen::Index n = A.rows();
  const VectorXd b = B.col(input);
  const RelativeDegree rd = relative_degree(A, b, c, tol);
  if (!rd.orders[0]) return MatrixXd(0, n);
  const int r = *rd.orders[0];

  std::vector<RowVectorXd> candidates;
  const double b_scale = tol * b.norm();
  const double B_scale = tol * spectral_norm(B);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (B.row(i).norm() <= B_scale) candidates.push_back(RowVectorXd::Unit(n, i));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::abs(b(i)) <= b_scale && B.row(i).norm() > B_scale) candidates.push_back(RowVectorXd::Unit(n, i));
  }
  const MatrixXd annihilators = kernel_basis(b.transpose(), b_scale);
  for (Eigen::Index j = 0; j < annihilators.cols(); ++j) candidates.push_back(annihilators.col(j).transpose());

  MatrixXd taken = output_derivative_rows(A, c, r);
  int rank = numerical_rank(row_normalised(taken), tol);
  for (const RowVectorXd& candidate : candidates) {
    if (taken.rows() == n) break;
    MatrixXd trial = stack_rows(taken, candidate);
    const int trial_rank = numerical_rank(row_normalised(trial), tol);
    if (trial_rank > rank) {
      taken = std::move(trial);
      rank = trial_rank;
    }
  }
  return taken.bottomRows(taken.rows() - r);
}

ZeroDynamics zero_dynamics(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c, int input,
                           const MatrixXd& eta_rows, double tol) {
  const Eigen::Index n = A.rows();
  if (input < 0 || input >= B.cols()) {
    throw std::invalid_argument(fmt::format("zero_dynamics: input column {} out of range 0..{}", input, B.cols() - 1));
  }
  ZeroDynamics zd;
  zd.input = input;
  const VectorXd b = B.col(input);
  zd.V_star = largest_invariant_subspace(A, b, c, tol);
  zd.W_star = smallest_conditioned_invariant_subspace(A, b, c, tol);
  const RelativeDegree rd = relative_degree(A, b, c, tol);
  if (!rd.orders[0]) {
    zd.reason = fmt::format("c A^k b_{} = 0 for every k < {}: the switching output has no relative degree with "
                            "respect to this input", input + 1, n);
    return zd;
  }
  const int r = *rd.orders[0];
  zd.relative_degree = r;

  const MatrixXd xi_rows = output_derivative_rows(A, c, r);
  const bool spans_complement =
      zd.V_star.cols() == n - r &&
      contains_subspace(orthogonal_complement(zd.V_star, tol), row_normalised(xi_rows).transpose(), tol);
  if (!spans_complement) {
    zd.reason = fmt::format("[c; c A; ...; c A^{}] does not span the complement of V* (dim V* = {}, expected {})",
                            r - 1, zd.V_star.cols(), n - r);
    return zd;
  }
  if (eta_rows.rows() != n - r || eta_rows.cols() != n) {
    zd.reason = fmt::format("the eta coordinates need {} rows of length {}, got {} x {}", n - r, n, eta_rows.rows(),
                            eta_rows.cols());
    return zd;
  }
  if ((eta_rows * b).norm() > tol * spectral_norm(eta_rows) * b.norm()) {
    zd.reason = fmt::format("the eta rows do not annihilate input column {}", input + 1);
    return zd;
  }
  zd.T = stack_rows(xi_rows, eta_rows);
  const int rank = numerical_rank(row_normalised(zd.T), tol);
  if (rank < n) {
    zd.reason = fmt::format("T_cd has rank {} < {}: the eta rows do not complete [c; c A; ...]", rank, n);
    return zd;
  }
  zd.A = zd.T * A * zd.T.inverse();
  zd.B = zd.T * B;
  zd.P = zd.A.bottomRightCorner(n - r, n - r);
  zd.R = zd.A.bottomLeftCorner(n - r, r);
  zd.Q = without_column(zd.B.bottomRows(n - r), input);
  zd.defined = true;
  return zd;
}

Proposition1Verdict proposition1(const MatrixXd& P, const MatrixXd& Q, const MatrixXd& R, double tol) {
  Proposition1Verdict v;
  const Eigen::Index k = P.rows();
  if (k == 0) {
    v.pq_controllable = v.condition1 = v.holds = true;
    v.reason = "the zero dynamics is empty";
    return v;
  }
  v.reachable_dimension = Q.cols() == 0 ? 0 : controllability_rank(P, Q, tol);
  if (v.reachable_dimension == k) {
    v.pq_controllable = v.condition1 = v.holds = true;
    v.reason = "(P, Q) is controllable: the other inputs steer eta without the switching output "
               "(u = Q^# (-R y_s + w))";
    return v;
  }
  MatrixXd QR(k, Q.cols() + R.cols());
  QR << Q, R;
  v.condition1 = controllability_rank(P, QR, tol) == k;

  MatrixXd reachable(k, 0);
  if (Q.cols() > 0) {
    const MatrixXd scaled = controllability_matrix(P / std::max(1.0, spectral_norm(P)), Q);
    reachable = range_basis(scaled, tol * spectral_norm(scaled));
  }
  const MatrixXd unreachable = orthogonal_complement(reachable, tol);
  v.p22_eigenvalues = sorted_eigenvalues(unreachable.transpose() * P * unreachable);
  const double imaginary_floor = tol * std::max(1.0, spectral_norm(P));
  v.condition2 = std::all_of(v.p22_eigenvalues.begin(), v.p22_eigenvalues.end(),
                             [&](const auto& lambda) { return std::abs(lambda.imag()) > imaginary_floor; });
  v.holds = v.condition1 && *v.condition2;
  const std::string header =
      fmt::format("(P, Q) is not controllable (reachable dimension {} of {})", v.reachable_dimension, k);
  if (!v.condition1) {
    v.reason = header + "; condition 1 fails: (P, [Q R]) is not controllable";
  } else if (!*v.condition2) {
    v.reason = header + "; condition 2 fails: P22 has an eigenvalue with zero imaginary part";
  } else {
    v.reason = header + "; both conditions hold: (P, [Q R]) is controllable and P22 has no real eigenvalue";
  }
  return v;
}

// ---------------------------------------------------------------------------
// Discretisation

DiscreteSystem discretise_with_delayed_state(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c,
                                             int delayed_state, double delayed_weight, double T) {
  const Eigen::Index n = A.rows();
  if (!(T > 0.0)) throw std::invalid_argument(fmt::format("discretise_with_delayed_state: T must be > 0, got {}", T));
  if (delayed_state < 0 || delayed_state >= n) {
    throw std::invalid_argument(fmt::format("discretise_with_delayed_state: state {} out of range", delayed_state));
  }
  DiscreteSystem d;
  d.T = T;
  d.A = MatrixXd::Zero(n + 1, n + 1);
  d.A.topLeftCorner(n, n) = MatrixXd::Identity(n, n) + T * A;
  d.A(n, delayed_state) = 1.0;
  d.B = MatrixXd::Zero(n + 1, B.cols());
  d.B.topRows(n) = T * B;
  d.C = MatrixXd::Zero(1, n + 1);
  d.C.leftCols(n) = c;
  d.C(0, n) = delayed_weight;
  return d;
}

}  // namespace supercav
