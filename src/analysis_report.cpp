#include "supercav/analysis.hpp"

#include "analysis_text.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <cmath>
#include <string_view>

namespace supercav {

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
