#include "supercav/analysis.hpp"

#include "supercav/closed_loop.hpp"
#include "supercav/controller_factory.hpp"
#include "supercav/dynamics.hpp"
#include "supercav/recorder.hpp"

#include <Eigen/LU>
#include <fmt/core.h>

#include <algorithm>
#include <cassert>
#include <cmath>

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
  // The samples sit millimetres from the wall. In a gap so wide that millimetres
  // vanish in its rounding (cavity.Rc = 1e300) they are not where the mode needs
  // them: that is the input's fault, not a broken invariant.
  const bool millimetres_resolved = std::abs((gap + 0.001) - gap - 0.001) <= 1e-9;
  for (const ModeSample& sample : samples) {
    if (!millimetres_resolved || planing_contact(vehicle.params, sample.x, sample.x_delayed, gap).mode != mode) {
      throw InputError("analysis", "cavity.Rc",
                       fmt::format("the cavity gap of {:.3g} m is too wide to sample states in every flight mode", gap));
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

namespace {

bool pole_before(const std::complex<double>& x, const std::complex<double>& y) {
  return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
}

// Roots of s^2 + damping s + stiffness, sorted.
std::array<std::complex<double>, 2> second_order_poles(double damping, double stiffness) {
  const std::complex<double> root = std::sqrt(std::complex<double>(damping * damping - 4.0 * stiffness));
  std::array<std::complex<double>, 2> poles{0.5 * (-damping + root), 0.5 * (-damping - root)};
  std::sort(poles.begin(), poles.end(), pole_before);
  return poles;
}

}  // namespace

TrackingLoopPoles tracking_loop_poles(const TrackingGains& gains) {
  return {second_order_poles(gains.k111, gains.k110), second_order_poles(gains.k221, gains.k220)};
}

std::vector<std::complex<double>> tracking_poles(const TrackingGains& gains) {
  const TrackingLoopPoles loops = tracking_loop_poles(gains);
  std::vector<std::complex<double>> poles(loops.depth.begin(), loops.depth.end());
  poles.insert(poles.end(), loops.pitch.begin(), loops.pitch.end());
  std::sort(poles.begin(), poles.end(), pole_before);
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

std::optional<ChosenContact> deepest_contact(const Scenario& scenario) {
  Scenario every_step = scenario;
  every_step.simulation.decimate = 1;
  const SimulationResult run = simulate(every_step);
  const auto column = [&](std::string_view name) -> const std::vector<double>& {
    const auto it = std::find(trajectory_columns.begin(), trajectory_columns.end(), name);
    assert(it != trajectory_columns.end());
    return run.trajectory.columns[static_cast<std::size_t>(it - trajectory_columns.begin())];
  };
  const auto& immersion = column("immersion");
  if (immersion.empty()) return std::nullopt;
  const auto deepest = static_cast<std::size_t>(std::max_element(immersion.begin(), immersion.end()) - immersion.begin());
  const double h = immersion[deepest];
  if (!(h > 0.0)) return std::nullopt;
  const VehicleParams& p = scenario.vehicle;
  const double gap = column("gap")[deepest];
  const double side = static_cast<PlaningMode>(column("mode")[deepest]) == PlaningMode::top_planing ? -1.0 : 1.0;
  const double ratio = (gap / p.R) / (h / p.R + gap / p.R);
  const double phi = (1.0 - ratio * ratio) * (1.0 + h / p.R) / (1.0 + 2.0 * h / p.R);
  const double force = column("planing_force")[deepest] / force_scale(p);
  ChosenContact chosen;
  chosen.contact = {h, -force / (side * p.V * p.V / p.L * phi)};
  chosen.source = "paper run";
  chosen.time = column("t")[deepest];
  chosen.mode = side > 0.0 ? PlaningMode::bottom_planing : PlaningMode::top_planing;
  return chosen;
}

std::vector<double> chart_delay_errors() {
  std::vector<double> errors;
  for (int i = -8; i <= 8; ++i) errors.push_back(0.1 * i);
  return errors;
}

std::vector<double> chart_bandwidths() { return {100.0, 125.0, 150.0, 175.0, 200.0, 300.0, 500.0, 1000.0}; }

namespace {

// The loop as built and the planing loop, for a vehicle whose law is defined.
void analyze_loops(const Scenario& scenario, const AnalysisOptions& options, VehicleAnalysis& a) {
  const ActuatorParams actuators = actuator_params(scenario.actuator);
  const Eigen::Vector2d bandwidths(actuators.fin.bandwidth, actuators.cavitator.bandwidth);
  LoopSettings settings;
  settings.bandwidths = bandwidths;
  settings.sample_time = controller_sample_time(scenario);
  settings.bandwidth_from = scenario.analysis.bandwidth_from;
  settings.bandwidth_to = scenario.analysis.bandwidth_to;
  settings.sample_time_from = scenario.analysis.sample_time_from;
  settings.sample_time_to = scenario.analysis.sample_time_to;
  a.loop = analyze_loop(a.vehicle.linear, a.gains, settings);

  const AnalysisParams& keys = scenario.analysis;
  if (keys.planing_immersion && keys.planing_angle) {
    a.planing_contact = ChosenContact{{*keys.planing_immersion, *keys.planing_angle}, "scenario", std::nullopt};
  } else {
    // One contact for every configuration: the paper run's, which also exists
    // when the configured settings diverge.
    a.planing_contact = deepest_contact(paper_scenario());
    if (!a.planing_contact) {
      a.planing_loop_reason = "the paper run never planes; set analysis.planing_immersion and analysis.planing_angle";
      return;
    }
    if (keys.planing_immersion) a.planing_contact->contact.immersion = *keys.planing_immersion;
    if (keys.planing_angle) a.planing_contact->contact.angle = *keys.planing_angle;
    if (keys.planing_immersion || keys.planing_angle) a.planing_contact->source = "scenario and paper run";
  }
  const FrozenContact& contact = a.planing_contact->contact;
  if (!(contact.immersion < scenario.vehicle.R)) {
    a.planing_loop_reason = fmt::format(
        "the paper run's deepest contact, h = {:.4g} m at t = {:.4g} s, lies outside the planing formula's range h < R = {:g} m",
        contact.immersion, a.planing_contact->time.value_or(0.0), scenario.vehicle.R);
    return;
  }
  PlaningLoopSettings planing;
  planing.contact = contact;
  planing.delay_error = scenario.controller.delay_error;
  planing.compensation = scenario.controller.planing_compensation;
  planing.bandwidths = bandwidths;
  if (options.planing_chart) {
    planing.chart_delay_errors = chart_delay_errors();
    planing.chart_bandwidths = chart_bandwidths();
  }
  PlaningLoopAnalysis loop = analyze_planing_loop(a.vehicle, a.gains, planing);
  if (loop.roots.empty()) {
    a.planing_loop_reason =
        "no characteristic root of the planing loop converged: at these settings its spectrum is out of reach "
        "of the root finder's discretisation of the delays";
    return;
  }
  a.planing_loop = std::move(loop);
}

// What the linear loops of the law leave out of the loop the scenario flies.
std::vector<std::string> loop_caveats(const Scenario& scenario) {
  std::vector<std::string> caveats;
  if (scenario.controller.type != controller_types().front()) {
    caveats.push_back(fmt::format("the scenario flies controller.type = \"{}\"; these loops are the paper's "
                                  "feedback-linearising law's with the scenario's gains",
                                  scenario.controller.type));
  }
  const ActuatorParams actuators = actuator_params(scenario.actuator);
  for (const auto& [name, channel] : {std::pair{"fin", actuators.fin}, std::pair{"cavitator", actuators.cavitator}}) {
    if (!channel.max_deflection && !channel.max_rate) continue;
    const std::string deflection = channel.max_deflection ? fmt::format("+-{:g} rad", *channel.max_deflection) : "";
    const std::string rate = channel.max_rate ? fmt::format("+-{:g} rad/s", *channel.max_rate) : "";
    caveats.push_back(fmt::format("the {} limits ({}{}{}) are left out: the results hold only while no limit is active",
                                  name, deflection, deflection.empty() || rate.empty() ? "" : ", ", rate));
  }
  return caveats;
}

}  // namespace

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

  if (a.linearisation.defined) {
    analyze_loops(scenario, options, a);
  } else {
    a.loop_reason = a.planing_loop_reason = fmt::format("the paper's law is undefined: {}", a.linearisation.reason);
  }
  a.loop_caveats = loop_caveats(scenario);
  a.claims = paper_claims(a);
  return a;
}

}  // namespace supercav
