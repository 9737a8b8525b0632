#include "supercav/analysis.hpp"

#include "analysis_text.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace supercav {

namespace {

bool orders_are(const std::vector<std::optional<int>>& orders, const std::vector<int>& expected) {
  if (orders.size() != expected.size()) return false;
  for (std::size_t i = 0; i < orders.size(); ++i) {
    if (!orders[i] || *orders[i] != expected[i]) return false;
  }
  return true;
}

bool close_to(const MatrixXd& computed, const MatrixXd& expected, double tol) {
  return computed.rows() == expected.rows() && computed.cols() == expected.cols() &&
         (computed - expected).norm() <= tol * std::max(1.0, expected.norm());
}

// Matches each expected value with the nearest unused computed one: rounding in
// the real parts of a conjugate pair must not make a sorted order disagree.
bool eigenvalues_match(std::vector<std::complex<double>> computed, const std::vector<std::complex<double>>& expected,
                       double relative) {
  if (computed.size() != expected.size()) return false;
  for (const auto& e : expected) {
    const auto nearest = std::min_element(computed.begin(), computed.end(), [&](const auto& x, const auto& y) {
      return std::abs(x - e) < std::abs(y - e);
    });
    if (std::abs(*nearest - e) > relative * std::max(1.0, std::abs(e))) return false;
    computed.erase(nearest);
  }
  return true;
}

Claim make_claim(std::string id, std::string statement, bool holds, std::string detail) {
  return {std::move(id), std::move(statement), holds ? ClaimStatus::holds : ClaimStatus::fails, std::move(detail)};
}

Claim undefined_claim(std::string id, std::string statement, std::string reason) {
  return {std::move(id), std::move(statement), ClaimStatus::undefined, std::move(reason)};
}

// Eq. 9 as printed: x̄ = [z, -V theta + w, theta, q].
MatrixXd printed_Tc(double V) {
  MatrixXd T = MatrixXd::Zero(4, 4);
  T(0, 0) = 1.0;
  T(1, 1) = -V;
  T(1, 2) = 1.0;
  T(2, 1) = 1.0;
  T(3, 3) = 1.0;
  return T;
}

// Eq. 15: two double integrators driven by v1 and v2.
MatrixXd chains_A() {
  MatrixXd A = MatrixXd::Zero(4, 4);
  A(0, 1) = 1.0;
  A(2, 3) = 1.0;
  return A;
}

MatrixXd chains_B() {
  MatrixXd B = MatrixXd::Zero(4, 2);
  B(1, 0) = 1.0;
  B(3, 1) = 1.0;
  return B;
}

std::vector<Claim> linear_claims(const VehicleAnalysis& a) {
  const double tol = a.options.rank_tolerance;
  std::vector<Claim> claims;
  claims.push_back(make_claim("kalman_rank", "(A, B) is controllable: Kalman rank 4",
                              a.kalman_rank == 4, fmt::format("rank {}", a.kalman_rank)));

  const RelativeDegree& rd = a.relative_degree;
  claims.push_back(make_claim(
      "relative_degree_free", "vector relative degree [2, 2] in free flight, r1 + r2 = n (eq. 12)",
      rd.defined && orders_are(rd.orders, {2, 2}),
      rd.defined ? fmt::format("r = {} from c_i A^k B", orders_text(rd.orders))
                 : fmt::format("r = {}: {}", orders_text(rd.orders), rd.reason)));
  for (const ModeRelativeDegree& m : a.modes) {
    if (m.mode == PlaningMode::free_flight) continue;
    const bool holds = m.defined_everywhere && m.constant && orders_are(m.orders, {2, 2});
    claims.push_back(make_claim(
        fmt::format("relative_degree_{}", mode_key(m.mode)),
        fmt::format("vector relative degree [2, 2] in {} (eq. 13)", mode_name(m.mode)), holds,
        m.defined_everywhere
            ? fmt::format("r = {} at {} of {} sample states (L_g L_f^k h on the mode's nonlinear vector field)",
                          orders_text(m.orders), m.constant ? m.samples : 0, m.samples)
            : fmt::format("r = {} (largest over samples): {}", orders_text(m.orders), m.reason)));
  }
  claims.push_back(make_claim("decoupling_invertible",
                              "the decoupling matrix CAB is invertible: the relative degree is pure (eqs. 7, 14)",
                              rd.decoupling_rank == 2, fmt::format("rank {} of 2", rd.decoupling_rank)));
  double deviation = 0.0;
  for (const ModeRelativeDegree& m : a.modes) deviation = std::max(deviation, m.decoupling_deviation);
  claims.push_back(make_claim("decoupling_same_in_all_modes",
                              "the decoupling matrix is the same in every mode, so one inversion serves all (eq. 14)",
                              deviation <= a.options.lie_tolerance,
                              fmt::format("largest relative deviation from CAB over all samples {:.2g}", deviation)));

  const std::string tc_statement = "T_c = [c1; c1 A; c2; c2 A] gives xbar = [z, w - V theta, theta, q] (eqs. 8-9)";
  const std::string ac_statement = "A_c and B_c have the chain structure of eq. 11";
  if (!a.canonical.defined) {
    claims.push_back(undefined_claim("canonical_coordinates", tc_statement, a.canonical.reason));
    claims.push_back(undefined_claim("canonical_form", ac_statement, a.canonical.reason));
  } else {
    claims.push_back(make_claim("canonical_coordinates", tc_statement,
                                close_to(a.canonical.T, printed_Tc(a.vehicle.params.V), tol),
                                "T_c from the rows c_i A^k compared with the printed matrix"));
    const MatrixXd& Ac = a.canonical.A;
    const MatrixXd& Bc = a.canonical.B;
    const double scale = std::max(1.0, Ac.norm());
    const bool chain_rows = (Ac.row(0) - RowVectorXd::Unit(4, 1)).norm() <= tol * scale &&
                            (Ac.row(2) - RowVectorXd::Unit(4, 3)).norm() <= tol * scale;
    const bool input_rows = Bc.row(0).norm() <= tol * Bc.norm() && Bc.row(2).norm() <= tol * Bc.norm();
    claims.push_back(make_claim("canonical_form", ac_statement, chain_rows && input_rows,
                                "rows 1 and 3 of A_c are [0 1 0 0] and [0 0 0 1]; rows 1 and 3 of B_c vanish"));
  }

  const std::string lin_statement = "feedback linearisation gives the same chains of integrators in every mode (eq. 15)";
  const std::string cl_statement =
      "closed-loop matrix of eq. 36 with the eigenvalues of eq. 40 (roots of s^2 + k111 s + k110, s^2 + k221 s + k220)";
  if (!a.linearisation.defined) {
    claims.push_back(undefined_claim("linearised_chains", lin_statement, a.linearisation.reason));
    claims.push_back(undefined_claim("closed_loop", cl_statement, a.linearisation.reason));
    return claims;
  }
  claims.push_back(make_claim("linearised_chains", lin_statement,
                              close_to(a.linearisation.A, chains_A(), tol) &&
                                  close_to(a.linearisation.B, chains_B(), tol),
                              "A_c - B_c F_inv and B_c (CAB)^-1 compared with eq. 15"));
  MatrixXd printed_closed_loop = chains_A();
  printed_closed_loop.row(1) = a.gain_matrix.row(0);
  printed_closed_loop.row(3) = a.gain_matrix.row(1);
  const auto poles = tracking_poles(a.gains);
  // A double root is only determined to about the square root of the rounding.
  const bool poles_match = eigenvalues_match(a.closed_loop_eigenvalues, poles, std::sqrt(tol));
  claims.push_back(make_claim(
      "closed_loop", cl_statement,
      close_to(*a.closed_loop, printed_closed_loop, tol) && poles_match,
      fmt::format("eigenvalues {} (eq. 40: {}){}", eigenvalues_text(a.closed_loop_eigenvalues),
                  eigenvalues_text(poles),
                  std::all_of(poles.begin(), poles.end(), [](auto z) { return z.real() < 0.0; }) ? ", stable"
                                                                                                  : ", not stable")));
  return claims;
}

std::vector<Claim> discrete_claims(const VehicleAnalysis& a) {
  const double tol = a.options.rank_tolerance;
  std::vector<Claim> claims;
  const std::string form_statement =
      "extended discrete system of eq. 25 with beta21 = beta42 = 1, beta22 = beta41 = 0, C_d = [1, 0, L, 0, -1]";
  if (!a.discrete) {
    claims.push_back(undefined_claim("discrete_form", form_statement, a.discrete_reason));
    return claims;
  }
  const DiscreteSystem& d = *a.discrete;
  MatrixXd Ad = MatrixXd::Identity(5, 5);
  Ad(0, 1) = Ad(2, 3) = d.T;
  Ad(4, 0) = 1.0;
  Ad(4, 4) = 0.0;
  MatrixXd Bd = MatrixXd::Zero(5, 2);
  Bd.topRows(4) = d.T * chains_B();
  MatrixXd Cd(1, 5);
  Cd << 1.0, 0.0, a.vehicle.params.L, 0.0, -1.0;
  claims.push_back(make_claim("discrete_form", form_statement,
                              close_to(d.A, Ad, tol) && close_to(d.B, Bd, tol) && close_to(d.C, Cd, tol),
                              fmt::format("T = {:g} s", d.T)));

  for (const InputZeroDynamics& z : a.zero_dynamics) {
    const ZeroDynamics& zd = z.decomposition;
    const int column = zd.input + 1;
    const auto id = [&](const char* what) { return fmt::format("{}_input{}", what, column); };
    const auto statement = [&](const std::string& what) { return fmt::format("input {}: {}", column, what); };
    const std::string rd_statement = statement("relative degree 2 of (A_d, b_d, C_d) (section IV.B)");
    if (zd.relative_degree == 0) {
      claims.push_back(undefined_claim(id("discrete_relative_degree"), rd_statement, zd.reason));
    } else {
      claims.push_back(make_claim(id("discrete_relative_degree"), rd_statement, zd.relative_degree == 2,
                                  fmt::format("r = {}", zd.relative_degree)));
    }
    const std::string v_statement = statement("V*^perp = span{c_s, c_s A_d}, V* by recursion (eq. 26)");
    const std::string p_statement = statement("P is upper triangular (eq. 30)");
    const std::string r_statement = statement("R has a zero first column and a zero third row (eq. 30)");
    const std::string q_statement = statement("Q = [0, 0, q31]^T with q31 != 0 (eq. 30)");
    const std::string pq_statement = statement("(P, Q) is controllable (section IV.B)");
    const std::string prop_statement = statement("the zero dynamics are controllable with y_s >= 0 (Proposition 1)");
    if (!zd.defined) {
      for (const auto& [key, text] : {std::pair{"v_star_complement", v_statement}, {"p_upper_triangular", p_statement},
                                      {"r_structure", r_statement}, {"q_structure", q_statement},
                                      {"pq_controllable", pq_statement}, {"proposition1", prop_statement}}) {
        claims.push_back(undefined_claim(id(key), text, zd.reason));
      }
      continue;
    }
    const MatrixXd xi_rows = zd.T.topRows(zd.relative_degree);
    const bool complement = zd.V_star.cols() == 3 &&
                            contains_subspace(orthogonal_complement(zd.V_star, tol), xi_rows.transpose(), tol);
    const MatrixXd both = subspace_sum(zd.V_star, zd.W_star, tol);
    claims.push_back(make_claim(id("v_star_complement"), v_statement, complement,
                                fmt::format("dim V* = {}, dim W* = {}, V* + W* has dimension {}", zd.V_star.cols(),
                                            zd.W_star.cols(), both.cols())));
    const double a_scale = tol * zd.A.norm();
    const double b_scale = tol * zd.B.norm();
    const MatrixXd& P = zd.P;
    const MatrixXd& R = zd.R;
    const MatrixXd& Q = zd.Q;
    // paper_eta_rows gives three rows, so a defined decomposition has r = 2.
    assert(P.rows() == 3 && R.rows() == 3 && R.cols() == 2 && Q.rows() == 3 && Q.cols() == 1);
    const bool upper = std::abs(P(1, 0)) <= a_scale && std::abs(P(2, 0)) <= a_scale && std::abs(P(2, 1)) <= a_scale;
    claims.push_back(make_claim(id("p_upper_triangular"), p_statement, upper,
                                fmt::format("below-diagonal entries {:.2g}, {:.2g}, {:.2g}", P(1, 0), P(2, 0), P(2, 1))));
    const bool r_shape = R.col(0).norm() <= a_scale && R.row(2).norm() <= a_scale;
    claims.push_back(make_claim(id("r_structure"), r_statement, r_shape,
                                fmt::format("|first column| {:.2g}, |third row| {:.2g}", R.col(0).norm(),
                                            R.row(2).norm())));
    const bool q_shape = std::abs(Q(0, 0)) <= b_scale && std::abs(Q(1, 0)) <= b_scale && std::abs(Q(2, 0)) > b_scale;
    claims.push_back(make_claim(id("q_structure"), q_statement, q_shape,
                                fmt::format("Q = [{:.3g}, {:.3g}, {:.3g}]", Q(0, 0), Q(1, 0), Q(2, 0))));
    claims.push_back(make_claim(id("pq_controllable"), pq_statement, z.verdict->pq_controllable,
                                fmt::format("rank of [Q, P Q, P^2 Q] = {} of 3", z.verdict->reachable_dimension)));
    claims.push_back(make_claim(id("proposition1"), prop_statement, z.verdict->holds, z.verdict->reason));
  }
  return claims;
}

}  // namespace

const char* to_string(ClaimStatus status) {
  switch (status) {
    case ClaimStatus::holds: return "holds";
    case ClaimStatus::fails: return "does not hold";
    case ClaimStatus::undefined: return "undefined";
  }
  return "?";
}

std::vector<Claim> paper_claims(const VehicleAnalysis& analysis) {
  std::vector<Claim> claims = linear_claims(analysis);
  const auto discrete = discrete_claims(analysis);
  claims.insert(claims.end(), discrete.begin(), discrete.end());
  return claims;
}

}  // namespace supercav
