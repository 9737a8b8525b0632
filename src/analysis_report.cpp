#include "supercav/analysis.hpp"
#include "supercav/number_text.hpp"

#include "analysis_text.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>

namespace supercav {

namespace {

using json = nlohmann::ordered_json;

json optional_json(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

json disk_json(const DiskMargin& d) {
  return {{"alpha", d.alpha},
          {"gain", {d.gain_lower, optional_json(d.gain_upper)}},
          {"phase_deg", d.phase_deg},
          {"frequency", d.frequency}};
}

json loop_json(const LoopAnalysis& loop) {
  json j;
  j["discrete"] = true;
  j["sample_time"] = loop.settings.sample_time;
  j["bandwidths"] = {{"fin", loop.settings.bandwidths[0]}, {"cavitator", loop.settings.bandwidths[1]}};
  j["state"] = {"z", "theta", "w", "q", "delta_f", "delta_c"};
  j["state_feedback"] = matrix_json(loop.law.K_x);
  j["reference_gain"] = matrix_json(loop.law.reference_gain);
  j["trim"] = {loop.law.trim[0], loop.law.trim[1]};
  j["Phi"] = matrix_json(loop.hold.Phi);
  j["Gamma"] = matrix_json(loop.hold.Gamma);
  j["closed_loop_matrix"] = matrix_json(loop.closed_loop);
  j["eigenvalues"] = eigenvalues_json(loop.eigenvalues);
  j["s_plane_eigenvalues"] = eigenvalues_json(loop.equivalent_s);
  j["continuous_eigenvalues"] = eigenvalues_json(loop.continuous_eigenvalues);
  j["spectral_radius"] = loop.spectral_radius;
  j["stable"] = loop.stable;
  json margins = json::object();
  for (const InputMargins& m : loop.margins) {
    json crossovers = json::array(), phase = json::array();
    for (const GainCrossover& c : m.classical.gain_crossovers) {
      crossovers.push_back({{"frequency", c.frequency}, {"phase_margin_deg", c.phase_margin_deg}, {"delay_s", c.delay_s}});
    }
    for (const PhaseCrossover& c : m.classical.phase_crossovers) {
      phase.push_back({{"frequency", c.frequency}, {"gain_factor", c.gain_factor}});
    }
    margins[m.input] = {{"gain_margin", {{"lower", m.classical.gain_margin_lower},
                                         {"upper", optional_json(m.classical.gain_margin_upper)}}},
                        {"phase_margin_deg", optional_json(m.classical.phase_margin_deg)},
                        {"delay_margin_s", optional_json(m.classical.delay_margin_s)},
                        {"gain_crossovers", std::move(crossovers)},
                        {"phase_crossovers", std::move(phase)},
                        {"disk", disk_json(m.disk)}};
  }
  j["margins"] = loop.stable ? margins : json(nullptr);
  j["disk_margin"] = loop.disk ? disk_json(*loop.disk) : json(nullptr);
  json boundaries = json::object();
  const auto search_json = [](const StabilitySearch& s) {
    return json{{"to", s.to},
                {"value", optional_json(s.value)},
                {"unstable_side", optional_json(s.unstable_side)},
                {"reason", s.reason}};
  };
  for (const LoopBoundary& b : loop.boundaries) {
    boundaries[b.parameter] = {{"start", b.start},
                               {"start_stable", b.start_stable},
                               {"down", search_json(b.down)},
                               {"up", search_json(b.up)}};
  }
  j["boundaries"] = std::move(boundaries);
  return j;
}

json planing_json(const VehicleAnalysis& a) {
  const PlaningLoopAnalysis& p = *a.planing_loop;
  const ChosenContact& c = *a.planing_contact;
  json j;
  j["contact"] = {{"immersion", p.contact.immersion},
                  {"angle", p.contact.angle},
                  {"source", c.source},
                  {"time", optional_json(c.time)},
                  {"mode", mode_key(c.mode)}};
  j["gap"] = a.vehicle.cavity.nominal_gap;
  j["tau"] = p.tau;
  j["tau_hat"] = p.tau_hat;
  j["gradient"] = {{"c_e", p.gradient.d_offset},
                   {"c_alpha", p.gradient.d_angle},
                   {"now", matrix_json(p.gradient.d_state.transpose())},
                   {"delayed", matrix_json(p.gradient.d_delayed.transpose())}};
  j["roots"] = eigenvalues_json(p.roots);
  j["spectral_abscissa"] = p.spectral_abscissa;
  j["stable"] = p.stable;
  json chart = json::array();
  for (const PlaningChartPoint& point : p.chart) {
    chart.push_back({{"delay_error", point.delay_error},
                     {"bandwidth", point.bandwidth},
                     {"spectral_abscissa", point.spectral_abscissa}});
  }
  j["chart"] = std::move(chart);
  return j;
}

std::string search_text(const StabilitySearch& s) {
  if (!s.value) return fmt::format("none to {:g} ({})", s.to, s.reason);
  // As many digits as it takes for the bracket's ends to read differently.
  const int digits = distinguishing_digits(*s.value, *s.unstable_side, 6);
  return fmt::format("stable at {:.{}g}, unstable at {:.{}g}", *s.value, digits, *s.unstable_side, digits);
}

std::string boundary_text(const LoopBoundary& b) {
  return fmt::format("{} from {:g} ({}): down, {}; up, {}", b.parameter, b.start,
                     b.start_stable ? "stable" : "unstable", search_text(b.down), search_text(b.up));
}

std::string optional_text(const std::optional<double>& value, const char* format_none = "none") {
  return value ? fmt::format("{:.4g}", *value) : std::string(format_none);
}

}  // namespace

nlohmann::ordered_json to_typed_json(const VehicleAnalysis& a) {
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
  if (a.loop) {
    j["loop"] = loop_json(*a.loop);
  } else {
    j["loop"] = nullptr;
    undefined["loop"] = a.loop_reason;
  }
  if (a.planing_loop) {
    j["planing_loop"] = planing_json(a);
  } else {
    j["planing_loop"] = nullptr;
    undefined["planing_loop"] = a.planing_loop_reason;
  }
  j["loop_caveats"] = a.loop_caveats;
  j["undefined"] = std::move(undefined);
  return j;
}

nlohmann::ordered_json to_json(const VehicleAnalysis& analysis) { return plain_json(to_typed_json(analysis)); }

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

  line("7. The loop as built: sampled law, actuators, free flight (docs/analysis.md)");
  for (const std::string& caveat : a.loop_caveats) line(fmt::format("  note (7 and 8): {}", caveat));
  if (a.loop) {
    const LoopAnalysis& loop = *a.loop;
    line(fmt::format("  sample time {:g} s (zero-order hold, exact discretisation), actuators {:g} (fin) and {:g} "
                     "(cavitator) rad/s",
                     loop.settings.sample_time, loop.settings.bandwidths[0], loop.settings.bandwidths[1]));
    out += matrix_text("state feedback K_x (u = K_x x + b^-1 (r - gv))", loop.law.K_x);
    line(fmt::format("  eigenvalues (z): {}", eigenvalues_text(loop.eigenvalues)));
    line(fmt::format("  as s = log(z)/T: {}", eigenvalues_text(loop.equivalent_s)));
    line(fmt::format("  continuous loop (T -> 0): {}", eigenvalues_text(loop.continuous_eigenvalues)));
    line(fmt::format("  spectral radius {:.8f}: {}", loop.spectral_radius, loop.stable ? "stable" : "NOT stable"));
    for (const InputMargins& m : loop.margins) {
      line(fmt::format("  {} broken, the other closed: gain margin [{:.4g}, {}], phase margin {} deg, delay margin {} s, "
                       "disk alpha {:.4g}",
                       m.input, m.classical.gain_margin_lower, optional_text(m.classical.gain_margin_upper, "inf"),
                       optional_text(m.classical.phase_margin_deg), optional_text(m.classical.delay_margin_s),
                       m.disk.alpha));
    }
    if (loop.disk) {
      line(fmt::format("  two-input disk margin: alpha {:.4g}, gains [{:.4g}, {}] and +-{:.4g} deg in both inputs at once "
                       "(worst at {:.4g} rad/s)",
                       loop.disk->alpha, loop.disk->gain_lower, optional_text(loop.disk->gain_upper, "inf"),
                       loop.disk->phase_deg, loop.disk->frequency));
    }
    for (const LoopBoundary& b : loop.boundaries) line(fmt::format("  boundary {}", boundary_text(b)));
  } else {
    line(fmt::format("  undefined: {}", a.loop_reason));
  }
  line("");

  line("8. The planing loop with both delays (docs/analysis.md)");
  if (a.planing_loop) {
    const PlaningLoopAnalysis& p = *a.planing_loop;
    const ChosenContact& c = *a.planing_contact;
    line(fmt::format("  frozen contact h0 = {:.5g} m, alpha0 = {:.5g} rad ({}{}), tau = {:g} s, tau_hat = {:g} s",
                     p.contact.immersion, p.contact.angle, c.source,
                     c.time ? fmt::format(", {} at t = {:.4f} s", mode_name(c.mode), *c.time) : "", p.tau, p.tau_hat));
    line(fmt::format("  dF_p = {:.6g} de {:+.6g} dalpha_g", p.gradient.d_offset, p.gradient.d_angle));
    line(fmt::format("  rightmost roots: {}", eigenvalues_text(p.roots)));
    line(fmt::format("  spectral abscissa {:.6g} 1/s: {}", p.spectral_abscissa, p.stable ? "stable" : "NOT stable"));
    if (!p.chart.empty()) {
      const auto worst = std::max_element(p.chart.begin(), p.chart.end(), [](const auto& x, const auto& y) {
        return x.spectral_abscissa < y.spectral_abscissa;
      });
      line(fmt::format("  chart: {} points; largest spectral abscissa {:.6g} 1/s at delay error {:+.1f}, {:g} rad/s",
                       p.chart.size(), worst->spectral_abscissa, worst->delay_error, worst->bandwidth));
    }
  } else {
    line(fmt::format("  undefined: {}", a.planing_loop_reason));
  }
  line("");

  line("Claims of the paper");
  for (const Claim& c : a.claims) {
    line(fmt::format("  {:<14} {} -- {}", to_string(c.status), c.statement, c.detail));
  }
  return out;
}

}  // namespace supercav
