#pragma once
/// Geometric and structural algorithms for linear systems x' = A x + B u, y = C x
/// (or their discrete counterparts): controllability, relative degree, canonical
/// coordinates, feedback linearisation, the invariant subspaces V* and W*, zero
/// dynamics and the paper's Proposition 1 (Vanek, Bokor, Balas, section IV).
///
/// Every rank decision is made from singular values against an explicit relative
/// tolerance `tol`; each function says what the tolerance is relative to.
/// Subspaces are passed and returned as matrices whose columns are an orthonormal
/// basis (n x 0 for the zero subspace). Steps that are undefined for the given
/// system (a singular decoupling matrix, a relative degree that does not exist)
/// are reported through `defined` and `reason`, never by NaN or an exception.

#include <Eigen/Core>

#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace supercav {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::VectorXd;

/// Default relative tolerance of the rank decisions.
inline constexpr double default_rank_tolerance = 1e-9;

// ---------------------------------------------------------------------------
// Subspaces

/// Largest singular value ||M||_2 (0 for an empty matrix).
double spectral_norm(const MatrixXd& M);

/// Number of singular values of `M` above tol * sigma_max(M) (0 for a zero or
/// empty matrix).
int numerical_rank(const MatrixXd& M, double tol);

/// Orthonormal basis of Im M: the left singular vectors whose singular value
/// exceeds the absolute `threshold`.
MatrixXd range_basis(const MatrixXd& M, double threshold);

/// Orthonormal basis of ker M: the right singular vectors whose singular value is
/// at most the absolute `threshold` (all of R^cols when M has no rows).
MatrixXd kernel_basis(const MatrixXd& M, double threshold);

/// Orthonormal basis of Im U + Im W; `tol` is relative to 1 (orthonormal inputs).
MatrixXd subspace_sum(const MatrixXd& U, const MatrixXd& W, double tol);

/// Orthonormal basis of Im U ∩ Im W for orthonormal U, W: U a for [U, -W] [a; b] = 0.
MatrixXd subspace_intersection(const MatrixXd& U, const MatrixXd& W, double tol);

/// Orthonormal basis of the preimage A^-1(S) = {x : A x ∈ Im S} = ker((I - S S^T) A)
/// for orthonormal S; `tol` is relative to ||A||_2.
MatrixXd preimage(const MatrixXd& A, const MatrixXd& S, double tol);

/// Orthonormal basis of the image A(Im S) = Im(A S) for orthonormal S; `tol` is
/// relative to ||A||_2.
MatrixXd image(const MatrixXd& A, const MatrixXd& S, double tol);

/// Orthonormal basis of the orthogonal complement of Im U (U orthonormal, n rows).
MatrixXd orthogonal_complement(const MatrixXd& U, double tol);

/// True when Im W ⊆ Im U: ||(I - U U^T) W||_2 <= tol ||W||_2 (U orthonormal).
bool contains_subspace(const MatrixXd& U, const MatrixXd& W, double tol);

/// Eigenvalues of a square matrix sorted by real part, then imaginary part.
std::vector<std::complex<double>> sorted_eigenvalues(const MatrixXd& A);

// ---------------------------------------------------------------------------
// Controllability

/// Kalman controllability matrix [B, A B, A^2 B, ..., A^(n-1) B] (n x n m).
MatrixXd controllability_matrix(const MatrixXd& A, const MatrixXd& B);

/// Rank of the controllability matrix, decided on the block-scaled matrix
/// [B, A B / s, ..., A^(n-1) B / s^(n-1)], s = max(1, ||A||_2), so that the powers
/// of A stay comparable (scaling the blocks does not change the exact rank);
/// `tol` is relative to its largest singular value. The pair is controllable when
/// the rank is n.
int controllability_rank(const MatrixXd& A, const MatrixXd& B, double tol);

// ---------------------------------------------------------------------------
// Relative degree and canonical coordinates (eqs. 7, 9, 11)

/// Vector relative degree of (A, B, C) (Definition 1 for LTI systems, eq. 7):
/// r_i is the smallest r with c_i A^(r-1) B != 0, the decoupling matrix has rows
/// c_i A^(r_i - 1) B, and the vector relative degree exists when every r_i does
/// and the decoupling matrix has rank p.
struct RelativeDegree {
  /// r_i per output; nullopt when c_i A^k B = 0 for every k < n (then for all k).
  std::vector<std::optional<int>> orders;
  /// p x m; row i is c_i A^(r_i - 1) B (the paper's CAB), a zero row when r_i is undefined.
  MatrixXd decoupling;
  /// Rank of the decoupling matrix after scaling each row to unit norm.
  int decoupling_rank = 0;
  /// Every r_i exists and the decoupling matrix has rank p.
  bool defined = false;
  /// Why the vector relative degree does not exist (empty when defined).
  std::string reason;
};

/// The relative-degree search shared by the linear and the nonlinear case: for
/// output i the first k < n whose row `markov(i, k)` (c_i A^k B, or
/// L_g L_f^k h_i at a point) has a norm above `threshold(i, k)` gives r_i = k + 1;
/// the decoupling rank is decided on the row-normalised matrix with `tol`.
RelativeDegree relative_degree_search(int outputs, int inputs, int n,
                                      const std::function<RowVectorXd(int, int)>& markov,
                                      const std::function<double(int, int)>& threshold, double tol);

/// Relative degree of (A, B, C). A product c_i A^k B counts as zero when its norm
/// is at most tol ||c_i|| ||A||^k ||B||; the decoupling rank uses `tol` relative
/// to the largest singular value of the row-normalised matrix.
RelativeDegree relative_degree(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol);

/// Rows c, c A, ..., c A^(count-1) stacked (count x n).
MatrixXd output_derivative_rows(const MatrixXd& A, const RowVectorXd& c, int count);

/// Canonical coordinates x̄ = T x with T = [c_1; c_1 A; ...; c_1 A^(r_1-1); c_2; ...]
/// (eq. 9), in which x̄' = A_c x̄ + B_c u with A_c = T A T^-1, B_c = T B (eq. 11):
/// each output becomes a chain of integrators whose last row carries the
/// invariants alpha_ijk. Defined when the relative degrees exist, sum to n and T
/// is nonsingular.
struct CanonicalForm {
  bool defined = false;
  std::string reason;                 ///< why not defined (empty when defined)
  std::vector<int> orders;            ///< r_i
  MatrixXd T;                         ///< T_c (eq. 9)
  MatrixXd A;                         ///< A_c = T_c A T_c^-1 (eq. 11)
  MatrixXd B;                         ///< B_c = T_c B (eq. 11)
  MatrixXd decoupling;                ///< c_i A^(r_i - 1) B, the rows of B_c at the chain ends
};

/// Canonical form of (A, B, C); `tol` as in relative_degree and, for the rank of
/// the row-normalised T_c, relative to its largest singular value.
CanonicalForm canonical_form(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol);

/// alpha_ijk = -(A_c)[last row of chain i, row k of chain j]: the coefficient with
/// which y_j^(k) enters y_i^(r_i) (eq. 11: z'' = -alpha110 z - alpha111 z' - ...).
/// Indices i, j count from 1 and k from 0, as in the paper.
struct ControllabilityInvariant {
  int i, j, k;
  double value;
};

/// All alpha_ijk of a defined canonical form, ordered by i, j, k.
std::vector<ControllabilityInvariant> controllability_invariants(const CanonicalForm& canonical);

/// Exact feedback linearisation in canonical coordinates (eqs. 14-15): with E the
/// rows of the chain ends and D the decoupling matrix, u = D^-1 (v - E A_c x̄)
/// turns x̄' = A_c x̄ + B_c u into chains of integrators x̄' = A_lin x̄ + B_lin v.
struct FeedbackLinearisation {
  bool defined = false;
  std::string reason;   ///< why not defined (empty when defined)
  MatrixXd F;           ///< D^-1 E A_c, the cancelling feedback (F_inv of eq. 36)
  MatrixXd D_inverse;   ///< D^-1
  MatrixXd A;           ///< A_lin = A_c - B_c F: nilpotent chains (eq. 15)
  MatrixXd B;           ///< B_lin = B_c D^-1: unit entries at the chain ends (eq. 15)
};

/// Linearises a defined canonical form; undefined when D is not square or its
/// row-normalised rank (tolerance `tol`) is below p.
FeedbackLinearisation feedback_linearise(const CanonicalForm& canonical, double tol);

/// Closed loop of the linearised chains with the outer-loop state feedback v = K x̄:
/// A_cl = A_c - B_c F_inv + B_c D^-1 K = A_lin + B_lin K (eq. 36).
MatrixXd closed_loop_matrix(const FeedbackLinearisation& linearised, const MatrixXd& K);

// ---------------------------------------------------------------------------
// Invariant subspaces (eqs. 17-20)

/// Largest (A, B)-invariant subspace V* in ker C, A V* ⊆ V* + Im B, by the
/// recursive subspace algorithm V_0 = ker C, V_(k+1) = ker C ∩ A^-1(V_k + Im B),
/// which stops when the dimension stops falling (at most n steps). `tol` is
/// relative to the norm of each matrix that a step applies.
MatrixXd largest_invariant_subspace(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol);

/// Smallest (C, A)-invariant subspace W* containing Im B, A (W* ∩ ker C) ⊆ W*, by
/// the dual recursion W_0 = Im B, W_(k+1) = Im B + A (W_k ∩ ker C), which stops
/// when the dimension stops growing. `tol` as in largest_invariant_subspace.
MatrixXd smallest_conditioned_invariant_subspace(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C,
                                                 double tol);

/// Invariant zeros from V*: the eigenvalues of A + B F restricted to V*, for any
/// friend F with (A + B F) V* ⊆ V*, found from A V = V X - B Y by least squares.
/// Defined when [V*, B] has full column rank (V* ∩ Im B = 0 and B of full rank),
/// so that the restriction X is unique.
struct InvariantZeros {
  bool defined = false;
  std::string reason;                         ///< why not defined (empty when defined)
  std::vector<std::complex<double>> zeros;    ///< sorted as sorted_eigenvalues
};

/// The invariant zeros of (A, B, C), rank decisions at relative tolerance `tol`;
/// for a SISO system they are the roots of the transfer function's numerator.
InvariantZeros invariant_zeros(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol);

// ---------------------------------------------------------------------------
// Zero dynamics with respect to a switching output (eqs. 21, 26-30)

/// Decomposition of x' = A x + b_p u_p + B̄ ū, y_s = c x (continuous or discrete
/// time alike) for the input column p: with r the relative degree of (A, b_p, c),
/// ξ = [c; c A; ...; c A^(r-1)] x spans V*^⊥ and η = N x with N b_p = 0 completes
/// the coordinates, T = [Ξ; N] (eq. 26). Then
///
///   η⁺ = P η + R ξ + Q ū     (eq. 29, or eq. 21 in continuous time),
///
/// where [R, P] = N A T^-1 split after r columns and Q = N B̄.
struct ZeroDynamics {
  bool defined = false;
  std::string reason;      ///< why not defined (empty when defined)
  int input = 0;           ///< p, counting from 0
  int relative_degree = 0; ///< r of (A, b_p, c)
  MatrixXd V_star;         ///< largest (A, b_p)-invariant subspace in ker c, by recursion
  MatrixXd W_star;         ///< smallest (c, A)-invariant subspace containing Im b_p
  MatrixXd T;              ///< T_cd = [Ξ; N]
  MatrixXd A;              ///< T A T^-1 (the whole decomposition, eqs. 27 and 29)
  MatrixXd B;              ///< T B
  MatrixXd P;              ///< (n-r) x (n-r)
  MatrixXd Q;              ///< (n-r) x (m-1): the other inputs
  MatrixXd R;              ///< (n-r) x r: the switching output and its derivatives
};

/// Rows N for the η coordinates of input column p, chosen to keep the zero
/// dynamics readable: first the unit rows e_i^T that annihilate every input
/// column (coordinates no input drives), then unit rows that annihilate b_p,
/// then an orthonormal basis of what is still missing in (Im b_p)^⊥, each taken
/// only when it is independent of Ξ and the rows already taken. Returns
/// (n - r) rows, or none when the relative degree of (A, b_p, c) does not exist.
/// `input` must be a column of B (0 <= input < m).
MatrixXd zero_dynamics_rows(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c, int input, double tol);

/// Zero dynamics of (A, B, c) for input column `input` in the coordinates
/// T = [Ξ; eta_rows]. Undefined, with the reason, when the relative degree of
/// (A, b_p, c) does not exist, when Ξ does not span the complement of the
/// recursively computed V*, when eta_rows b_p != 0, or when T is singular.
/// Throws std::invalid_argument when `input` is not a column of B.
ZeroDynamics zero_dynamics(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c, int input,
                           const MatrixXd& eta_rows, double tol);

/// Verdict of Proposition 1 on η' = P η + Q ū + R y_s with y_s >= 0 in one mode.
/// If (P, Q) is controllable, η is controllable without y_s (ū = Q^# (-R y_s + w)).
/// Otherwise the conditions are (1) (P, [Q R]) controllable and (2), in the
/// decomposition by the reachable subspace of (P, Q) (eqs. 22-23), no eigenvalue
/// of P22 has zero imaginary part.
struct Proposition1Verdict {
  bool pq_controllable = false;          ///< (P, Q) controllable: η needs no y_s
  bool condition1 = false;               ///< (P, [Q R]) controllable
  std::optional<bool> condition2;        ///< eigenvalues of P22 not real; checked only when (P, Q) is not controllable
  int reachable_dimension = 0;           ///< dim R(P, Q)
  std::vector<std::complex<double>> p22_eigenvalues;  ///< empty when (P, Q) is controllable
  bool holds = false;                    ///< η controllable with unconstrained ū and y_s >= 0
  std::string reason;                    ///< one sentence saying which condition decided
};

/// Proposition 1 for (P, Q, R); `tol` as in controllability_rank. Q may have no
/// columns (a single-input system), then only y_s acts.
Proposition1Verdict proposition1(const MatrixXd& P, const MatrixXd& Q, const MatrixXd& R, double tol);

// ---------------------------------------------------------------------------
// Discretisation with a delayed output (eqs. 24-25)

/// Forward-difference discretisation of x' = A x + B v with sample time T,
/// extended by one state that holds x_k one sample earlier (eqs. 24-25):
///
///   [x; x_k,prev](t+1) = [[I + T A, 0], [e_k^T, 0]] [x; x_k,prev](t) + [T B; 0] v(t),
///   y_s = [c, d] [x; x_k,prev]  (y_s = c x(t) + d x_k(t - T)).
struct DiscreteSystem {
  double T = 0.0;  ///< sample time, s
  MatrixXd A;      ///< A_d, (n+1) x (n+1)
  MatrixXd B;      ///< B_d, (n+1) x m
  MatrixXd C;      ///< C_d, 1 x (n+1)
};

/// Builds A_d, B_d, C_d as above for the delayed state `delayed_state` (from 0)
/// with weight `delayed_weight`. Throws std::invalid_argument for T <= 0 or an
/// index out of range (caller errors; scenario validation catches bad T first).
DiscreteSystem discretise_with_delayed_state(const MatrixXd& A, const MatrixXd& B, const RowVectorXd& c,
                                             int delayed_state, double delayed_weight, double T);

}  // namespace supercav
