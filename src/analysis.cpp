#include "supercav/analysis.hpp"

#include "supercav/dynamics.hpp"

#include <Eigen/LU>
#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string_view>

namespace supercav {

namespace {

// Central differences move the state by this fraction of (1 + ||x||): small
// enough to stay inside one flight mode (the samples sit at least 1 mm from the
// switching surface), large enough for the nested differences to keep ~8 digits.
constexpr double finite_difference_step = 1e-5;

double step_along(const VectorXd& x, const VectorXd& direction) {
  const double norm = direction.norm();
  return norm > 0.0 ? finite_difference_step * (1.0 + x.norm()) / norm : 0.0;
}

// L_f^k (c x) at x: exact for k <= 1 (L_f (c x) = c f(x)), nested central
// differences along f above.
double lie_power(const VectorField& f, const RowVectorXd& c, const VectorXd& x, int k) {
  if (k == 0) return (c * x).value();
  if (k == 1) return (c * f(x)).value();
  const VectorXd direction = f(x);
  const double s = step_along(x, direction);
  if (s == 0.0) return 0.0;
  return (lie_power(f, c, x + s * direction, k - 1) - lie_power(f, c, x - s * direction, k - 1)) / (2.0 * s);
}

MatrixXd jacobian(const VectorField& f, const VectorXd& x) {
  const Eigen::Index n = x.size();
  MatrixXd J(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const VectorXd e = VectorXd::Unit(n, j);
    const double s = step_along(x, e);
    J.col(j) = (f(x + s * e) - f(x - s * e)) / (2.0 * s);
  }
  return J;
}

MatrixXd output_matrix() {
  MatrixXd C = MatrixXd::Zero(2, 4);
  C(0, 0) = 1.0;
  C(1, 1) = 1.0;
  return C;
}

const char* mode_name(PlaningMode mode) {
  switch (mode) {
    case PlaningMode::free_flight: return "free flight";
    case PlaningMode::bottom_planing: return "bottom planing";
    case PlaningMode::top_planing: return "top planing";
  }
  return "?";
}

const char* mode_key(PlaningMode mode) {
  switch (mode) {
    case PlaningMode::free_flight: return "free";
    case PlaningMode::bottom_planing: return "bottom_planing";
    case PlaningMode::top_planing: return "top_planing";
  }
  return "?";
}

std::string orders_text(const std::vector<std::optional<int>>& orders) {
  std::vector<std::string> parts;
  for (const auto& r : orders) parts.push_back(r ? std::to_string(*r) : "undefined");
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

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

std::string complex_text(std::complex<double> z) {
  // A double root comes out split by about sqrt(rounding); show it as real then.
  if (std::abs(z.imag()) <= 1e-6 * std::max(1.0, std::abs(z))) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? "-" : "+", std::abs(z.imag()));
}

std::string eigenvalues_text(const std::vector<std::complex<double>>& values) {
  std::vector<std::string> parts;
  for (const auto& z : values) parts.push_back(complex_text(z));
  return fmt::format("{}", fmt::join(parts, ", "));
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

// ---------------------------------------------------------------------------
// Text report

std::string matrix_text(const std::string& name, const MatrixXd& M) {
  const double floor = 1e-12 * (M.size() ? M.cwiseAbs().maxCoeff() : 0.0);
  std::string out = fmt::format("  {} =\n", name);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += "    [";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      const double v = std::abs(M(i, j)) <= floor ? 0.0 : M(i, j);
      out += fmt::format(" {:>12.6g}", v);
    }
    out += " ]\n";
  }
  return out;
}

nlohmann::ordered_json matrix_json(const MatrixXd& M) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::ordered_json eigenvalues_json(const std::vector<std::complex<double>>& values) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& z : values) out.push_back({z.real(), z.imag()});
  return out;
}

nlohmann::ordered_json orders_json(const std::vector<std::optional<int>>& orders) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& r : orders) out.push_back(r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json(nullptr));
  return out;
}

}  // namespace

RelativeDegree relative_degree_at(const VectorField& f, const MatrixXd& G, const MatrixXd& C, const VectorXd& x0,
                                  double tol) {
  const double norm_J = spectral_norm(jacobian(f, x0));
  const double norm_G = spectral_norm(G);
  const auto markov = [&](int i, int k) -> RowVectorXd {
    const RowVectorXd c = C.row(i);
    RowVectorXd row(G.cols());
    for (Eigen::Index j = 0; j < G.cols(); ++j) {
      const VectorXd g = G.col(j);
      const double s = step_along(x0, g);
      row(j) = s == 0.0 ? 0.0 : (lie_power(f, c, x0 + s * g, k) - lie_power(f, c, x0 - s * g, k)) / (2.0 * s);
    }
    return row;
  };
  const auto threshold = [&](int i, int k) { return tol * C.row(i).norm() * std::pow(norm_J, k) * norm_G; };
  return relative_degree_search(static_cast<int>(C.rows()), static_cast<int>(G.cols()), static_cast<int>(x0.size()),
                                markov, threshold, tol);
}

VectorField planing_vector_field(const Vehicle& vehicle, const PlantState& x_delayed) {
  return [vehicle, x_delayed](const VectorXd& x) -> VectorXd {
    return plant_derivative(vehicle, PlantState(x), x_delayed, Deflection::Zero(), vehicle.cavity.nominal_gap);
  };
}

std::vector<ModeSample> mode_sample_states(const Vehicle& vehicle, PlaningMode mode) {
  const double gap = vehicle.cavity.nominal_gap;
  std::vector<double> offsets;
  switch (mode) {
    case PlaningMode::free_flight: offsets = {-0.5 * gap, 0.0, 0.5 * gap}; break;
    case PlaningMode::bottom_planing: offsets = {gap + 0.001, gap + 0.005, gap + 0.02}; break;
    case PlaningMode::top_planing: offsets = {-gap - 0.001, -gap - 0.005, -gap - 0.02}; break;
  }
  const PlantState delayed_states[] = {PlantState::Zero(), PlantState(0.02, -0.01, 0.6, -0.3)};
  std::vector<ModeSample> samples;
  for (double e : offsets) {
    for (double theta : {-0.02, 0.015}) {
      for (double w : {-1.5, 0.8}) {
        for (double q : {-0.7, 0.4}) {
          for (const PlantState& x_delayed : delayed_states) {
            const double z = e - vehicle.params.L * theta + x_delayed[0];
            samples.push_back({PlantState(z, theta, w, q), x_delayed});
          }
        }
      }
    }
  }
  return samples;
}

ModeRelativeDegree mode_relative_degree(const Vehicle& vehicle, PlaningMode mode, double tol) {
  ModeRelativeDegree result;
  result.mode = mode;
  const MatrixXd C = output_matrix();
  const MatrixXd B = vehicle.linear.B;
  const MatrixXd CAB = vehicle.linear.b;
  const auto samples = mode_sample_states(vehicle, mode);
  result.samples = static_cast<int>(samples.size());
  result.constant = true;
  result.defined_everywhere = true;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const ModeSample& sample = samples[s];
    assert(planing_contact(vehicle.params, sample.x, sample.x_delayed, vehicle.cavity.nominal_gap).mode == mode);
    const RelativeDegree rd = relative_degree_at(planing_vector_field(vehicle, sample.x_delayed), B, C, sample.x, tol);
    if (s == 0) result.orders = rd.orders;
    if (rd.orders != result.orders) result.constant = false;
    for (std::size_t i = 0; i < rd.orders.size(); ++i) {
      // An order that is undefined at one sample stays undefined for the mode.
      if (!rd.orders[i] || !result.orders[i]) {
        result.orders[i] = std::nullopt;
      } else {
        result.orders[i] = std::max(*result.orders[i], *rd.orders[i]);
      }
    }
    if (!rd.defined && result.defined_everywhere) {
      result.defined_everywhere = false;
      result.reason = fmt::format("at sample {} (x = [{:.4g}, {:.4g}, {:.4g}, {:.4g}]): {}", s + 1, sample.x[0],
                                  sample.x[1], sample.x[2], sample.x[3], rd.reason);
    }
    result.decoupling_deviation =
        std::max(result.decoupling_deviation, (rd.decoupling - CAB).norm() / std::max(CAB.norm(), 1e-300));
  }
  return result;
}

RowVectorXd switching_row(const VehicleParams& params) {
  RowVectorXd c(4);
  c << 1.0, params.L, 0.0, 0.0;
  return c;
}

MatrixXd tracking_gain_matrix(const TrackingGains& gains) {
  MatrixXd K = MatrixXd::Zero(2, 4);
  K(0, 0) = -gains.k110;
  K(0, 1) = -gains.k111;
  K(1, 2) = -gains.k220;
  K(1, 3) = -gains.k221;
  return K;
}

std::vector<std::complex<double>> tracking_poles(const TrackingGains& gains) {
  std::vector<std::complex<double>> poles;
  for (const auto& [damping, stiffness] : {std::pair{gains.k111, gains.k110}, std::pair{gains.k221, gains.k220}}) {
    const std::complex<double> root = std::sqrt(std::complex<double>(damping * damping - 4.0 * stiffness));
    poles.push_back(0.5 * (-damping + root));
    poles.push_back(0.5 * (-damping - root));
  }
  std::sort(poles.begin(), poles.end(), [](const auto& x, const auto& y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return poles;
}

MatrixXd paper_eta_rows(const DiscreteSystem& discrete, int input) {
  assert(discrete.A.rows() == 5);
  const VectorXd b = discrete.B.col(input);
  MatrixXd N = MatrixXd::Zero(3, 5);
  N(0, 0) = 1.0;
  N(1, 2) = 1.0;
  N(2, 1) = b(3);
  N(2, 3) = -b(1);
  return N;
}

const char* to_string(ClaimStatus status) {
  switch (status) {
    case ClaimStatus::holds: return "holds";
    case ClaimStatus::fails: return "does not hold";
    case ClaimStatus::undefined: return "undefined";
  }
  return "?";
}

VehicleAnalysis analyze(const Scenario& scenario, const AnalysisOptions& options) {
  VehicleAnalysis a;
  a.name = scenario.name;
  a.vehicle = make_vehicle(scenario.vehicle, scenario.transom_radius);
  a.gains = scenario.controller.gains;
  a.options = options;
  const double tol = options.rank_tolerance;

  a.A = a.vehicle.linear.A;
  a.B = a.vehicle.linear.B;
  a.C = output_matrix();
  a.open_loop_eigenvalues = sorted_eigenvalues(a.A);
  a.kalman_rank = controllability_rank(a.A, a.B, tol);
  a.relative_degree = relative_degree(a.A, a.B, a.C, tol);
  for (PlaningMode mode : {PlaningMode::free_flight, PlaningMode::bottom_planing, PlaningMode::top_planing}) {
    a.modes.push_back(mode_relative_degree(a.vehicle, mode, options.lie_tolerance));
  }
  a.canonical = canonical_form(a.A, a.B, a.C, tol);
  a.invariants = controllability_invariants(a.canonical);
  a.linearisation = feedback_linearise(a.canonical, tol);
  a.gain_matrix = tracking_gain_matrix(a.gains);

  if (a.linearisation.defined) {
    a.closed_loop = closed_loop_matrix(a.linearisation, a.gain_matrix);
    a.closed_loop_eigenvalues = sorted_eigenvalues(*a.closed_loop);
    // The switching output in canonical coordinates; the gap only shifts the
    // surface, which does not change the zero dynamics.
    const RowVectorXd c_switch = switching_row(a.vehicle.params) * a.canonical.T.inverse();
    const double T = scenario.discrete_sample_time.value_or(a.vehicle.delay);
    a.discrete = discretise_with_delayed_state(a.linearisation.A, a.linearisation.B, c_switch, 0, -1.0, T);
    for (int input = 0; input < 2; ++input) {
      InputZeroDynamics z;
      z.decomposition = zero_dynamics(a.discrete->A, a.discrete->B, a.discrete->C.row(0), input,
                                      paper_eta_rows(*a.discrete, input), tol);
      if (z.decomposition.defined) z.verdict = proposition1(z.decomposition.P, z.decomposition.Q, z.decomposition.R, tol);
      a.zero_dynamics.push_back(std::move(z));
    }
  } else {
    a.discrete_reason = fmt::format("no feedback linearisation: {}", a.linearisation.reason);
  }

  a.claims = linear_claims(a);
  const auto discrete = discrete_claims(a);
  a.claims.insert(a.claims.end(), discrete.begin(), discrete.end());
  return a;
}

nlohmann::ordered_json to_json(const VehicleAnalysis& a) {
  using json = nlohmann::ordered_json;
  json undefined = json::object();
  json j;
  j["scenario"] = a.name;
  j["tolerances"] = {{"rank", a.options.rank_tolerance}, {"lie", a.options.lie_tolerance}};
  j["A"] = matrix_json(a.A);
  j["B"] = matrix_json(a.B);
  j["open_loop_eigenvalues"] = eigenvalues_json(a.open_loop_eigenvalues);
  j["kalman_rank"] = a.kalman_rank;

  json rd = json::object();
  rd["free"] = orders_json(a.relative_degree.orders);
  json samples = json::object();
  for (const ModeRelativeDegree& m : a.modes) {
    if (m.mode != PlaningMode::free_flight) rd[mode_key(m.mode)] = orders_json(m.orders);
    samples[mode_key(m.mode)] = {{"samples", m.samples},
                                 {"orders", orders_json(m.orders)},
                                 {"constant", m.constant},
                                 {"defined_everywhere", m.defined_everywhere},
                                 {"decoupling_deviation", m.decoupling_deviation}};
    if (!m.defined_everywhere) undefined[fmt::format("relative_degree.{}", mode_key(m.mode))] = m.reason;
  }
  if (!a.relative_degree.defined) undefined["relative_degree.free"] = a.relative_degree.reason;
  j["relative_degree"] = rd;
  j["relative_degree_samples"] = samples;
  j["decoupling_matrix"] = matrix_json(a.relative_degree.decoupling);

  if (a.canonical.defined) {
    j["Tc"] = matrix_json(a.canonical.T);
    j["Ac"] = matrix_json(a.canonical.A);
    j["Bc"] = matrix_json(a.canonical.B);
    json alpha = json::object();
    for (const auto& inv : a.invariants) alpha[fmt::format("{}{}{}", inv.i, inv.j, inv.k)] = inv.value;
    j["alpha"] = alpha;
  } else {
    for (const char* key : {"Tc", "Ac", "Bc", "alpha"}) {
      j[key] = nullptr;
      undefined[key] = a.canonical.reason;
    }
  }

  if (a.linearisation.defined) {
    j["feedback_linearised"] = {{"F_inv", matrix_json(a.linearisation.F)},
                                {"A", matrix_json(a.linearisation.A)},
                                {"B", matrix_json(a.linearisation.B)}};
    j["outer_loop_gain"] = matrix_json(a.gain_matrix);
    j["closed_loop_matrix"] = matrix_json(*a.closed_loop);
    j["closed_loop_eigenvalues"] = eigenvalues_json(a.closed_loop_eigenvalues);
  } else {
    for (const char* key : {"feedback_linearised", "closed_loop_matrix", "closed_loop_eigenvalues"}) {
      j[key] = nullptr;
      undefined[key] = a.linearisation.reason;
    }
    j["outer_loop_gain"] = matrix_json(a.gain_matrix);
  }

  if (a.discrete) {
    json d;
    d["T"] = a.discrete->T;
    d["Ad"] = matrix_json(a.discrete->A);
    d["Bd"] = matrix_json(a.discrete->B);
    d["Cd"] = matrix_json(a.discrete->C);
    json zero = json::array();
    for (const InputZeroDynamics& z : a.zero_dynamics) {
      const ZeroDynamics& zd = z.decomposition;
      json item;
      item["input"] = zd.input + 1;
      item["relative_degree"] = zd.relative_degree > 0 ? json(zd.relative_degree) : json(nullptr);
      item["V_star_dimension"] = zd.V_star.cols();
      item["W_star_dimension"] = zd.W_star.cols();
      item["V_star"] = matrix_json(zd.V_star);
      if (zd.defined) {
        item["Tcd"] = matrix_json(zd.T);
        item["P"] = matrix_json(zd.P);
        item["Q"] = matrix_json(zd.Q);
        item["R"] = matrix_json(zd.R);
        const Proposition1Verdict& v = *z.verdict;
        item["pq_controllable"] = v.pq_controllable;
        item["proposition1"] = {{"holds", v.holds},
                                {"pq_controllable", v.pq_controllable},
                                {"condition1", v.condition1},
                                {"condition2", v.condition2 ? json(*v.condition2) : json(nullptr)},
                                {"reachable_dimension", v.reachable_dimension},
                                {"P22_eigenvalues", eigenvalues_json(v.p22_eigenvalues)},
                                {"reason", v.reason}};
      } else {
        for (const char* key : {"Tcd", "P", "Q", "R", "pq_controllable", "proposition1"}) item[key] = nullptr;
        item["undefined"] = zd.reason;
        undefined[fmt::format("discrete.zero_dynamics[{}]", zd.input + 1)] = zd.reason;
      }
      zero.push_back(std::move(item));
    }
    d["zero_dynamics"] = std::move(zero);
    j["discrete"] = std::move(d);
  } else {
    j["discrete"] = nullptr;
    undefined["discrete"] = a.discrete_reason;
  }

  json claims = json::array();
  for (const Claim& c : a.claims) {
    claims.push_back({{"id", c.id}, {"statement", c.statement}, {"status", to_string(c.status)}, {"detail", c.detail}});
  }
  j["claims"] = std::move(claims);
  j["undefined"] = std::move(undefined);
  return j;
}

nlohmann::ordered_json analysis_json(const Scenario& scenario, const AnalysisOptions& options) {
  return to_json(analyze(scenario, options));
}

std::string format_report(const VehicleAnalysis& a) {
  const VehicleParams& p = a.vehicle.params;
  std::string out;
  auto line = [&out](std::string_view text) {
    out += text;
    out += '\n';
  };

  line(fmt::format("supercav analysis of scenario '{}' (paper section IV)", a.name));
  line(fmt::format("V = {:g} m/s, L = {:g} m, tau = L/V = {:g} s, nominal gap Delta0 = {:.6g} m", p.V, p.L,
                   a.vehicle.delay, a.vehicle.cavity.nominal_gap));
  line(fmt::format("tolerances: rank {:g} (relative, SVD), Lie derivatives {:g} (relative)",
                   a.options.rank_tolerance, a.options.lie_tolerance));
  line("");

  line("1. Linear part, x = [z, theta, w, q], u = [delta_f, delta_c], y = [z, theta]");
  out += matrix_text("A", a.A);
  out += matrix_text("B", a.B);
  line(fmt::format("  open-loop eigenvalues: {}", eigenvalues_text(a.open_loop_eigenvalues)));
  line(fmt::format("  Kalman rank of (A, B): {} of 4", a.kalman_rank));
  line("");

  line("2. Vector relative degree (Definition 1, eqs. 12-13)");
  line(fmt::format("  free flight, linear algorithm (c_i A^k B): {}{}", orders_text(a.relative_degree.orders),
                   a.relative_degree.defined ? "" : fmt::format(" -- {}", a.relative_degree.reason)));
  for (const ModeRelativeDegree& m : a.modes) {
    line(fmt::format("  {}, L_g L_f^k h on the mode's nonlinear vector field at {} sample states: {} ({}{}); "
                     "decoupling matrix within {:.2g} of CAB",
                     mode_name(m.mode), m.samples, orders_text(m.orders),
                     m.constant ? "the same at every sample" : "varies; largest shown",
                     m.defined_everywhere ? "" : fmt::format("; {}", m.reason), m.decoupling_deviation));
  }
  out += matrix_text("decoupling matrix CAB", a.relative_degree.decoupling);
  line(fmt::format("  rank {} of 2", a.relative_degree.decoupling_rank));
  line("");

  line("3. Canonical coordinates xbar = T_c x (eqs. 8-11)");
  if (a.canonical.defined) {
    out += matrix_text("T_c", a.canonical.T);
    out += matrix_text("A_c", a.canonical.A);
    out += matrix_text("B_c", a.canonical.B);
    std::vector<std::string> parts;
    for (const auto& inv : a.invariants) parts.push_back(fmt::format("alpha{}{}{} = {:.6g}", inv.i, inv.j, inv.k, inv.value));
    line(fmt::format("  invariants: {}", fmt::join(parts, ", ")));
  } else {
    line(fmt::format("  undefined: {}", a.canonical.reason));
  }
  line("");

  line("4. Feedback linearisation and tracking loop (eqs. 15, 34, 36, 40)");
  if (a.linearisation.defined) {
    out += matrix_text("F_inv = (CAB)^-1 E A_c", a.linearisation.F);
    out += matrix_text("A_lin = A_c - B_c F_inv", a.linearisation.A);
    out += matrix_text("B_lin = B_c (CAB)^-1", a.linearisation.B);
    line(fmt::format("  gains k110 = {:g}, k111 = {:g}, k220 = {:g}, k221 = {:g}", a.gains.k110, a.gains.k111,
                     a.gains.k220, a.gains.k221));
    out += matrix_text("closed-loop matrix A_cl", *a.closed_loop);
    line(fmt::format("  closed-loop eigenvalues: {}", eigenvalues_text(a.closed_loop_eigenvalues)));
  } else {
    line(fmt::format("  undefined: {}", a.linearisation.reason));
  }
  line("");

  if (a.discrete) {
    const DiscreteSystem& d = *a.discrete;
    line(fmt::format("5. Extended discrete system (eqs. 24-25), T = {:g} s{}", d.T,
                     std::abs(d.T - a.vehicle.delay) <= 1e-12 * a.vehicle.delay
                         ? " = tau: the fifth state is z(t - tau)"
                         : fmt::format(" != tau = {:g} s: the fifth state is z one sample earlier, not z(t - tau)",
                                       a.vehicle.delay)));
    out += matrix_text("A_d", d.A);
    out += matrix_text("B_d", d.B);
    out += matrix_text("C_d", d.C);
    for (const InputZeroDynamics& z : a.zero_dynamics) {
      const ZeroDynamics& zd = z.decomposition;
      line("");
      line(fmt::format("6.{} Zero dynamics with respect to y_s, input column {} (eqs. 26-30)", zd.input + 1,
                       zd.input + 1));
      line(fmt::format("  relative degree {}, dim V* = {} (recursive algorithm), dim W* = {}", zd.relative_degree,
                       zd.V_star.cols(), zd.W_star.cols()));
      if (!zd.defined) {
        line(fmt::format("  undefined: {}", zd.reason));
        continue;
      }
      out += matrix_text("T_cd", zd.T);
      out += matrix_text("P", zd.P);
      out += matrix_text("Q", zd.Q);
      out += matrix_text("R", zd.R);
      line(fmt::format("  Proposition 1: {} -- {}", z.verdict->holds ? "controllable" : "not controllable",
                       z.verdict->reason));
    }
  } else {
    line("5. Extended discrete system (eqs. 24-25)");
    line(fmt::format("  undefined: {}", a.discrete_reason));
  }
  line("");

  line("Claims of the paper");
  for (const Claim& c : a.claims) {
    line(fmt::format("  {:<14} {} -- {}", to_string(c.status), c.statement, c.detail));
  }
  return out;
}

}  // namespace supercav
