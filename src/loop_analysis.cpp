#include "supercav/loop_analysis.hpp"

#include "supercav/linear_systems.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>
#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace supercav {

namespace {

using Complex = std::complex<double>;

constexpr double pi = std::numbers::pi;

// Bisection of a sign change of g on [a, b] to a relative width `tol`.
double refine_root(const std::function<double(double)>& g, double a, double b, double tol = 1e-12) {
  double ga = g(a);
  while (b - a > tol * std::abs(b)) {
    const double c = 0.5 * (a + b);
    const double gc = g(c);
    if ((gc < 0.0) == (ga < 0.0)) {
      a = c;
      ga = gc;
    } else {
      b = c;
    }
  }
  return 0.5 * (a + b);
}

double wrap_to_two_pi(double angle) {
  const double wrapped = std::fmod(angle, 2.0 * pi);
  return wrapped < 0.0 ? wrapped + 2.0 * pi : wrapped;
}

// Gamma for a held input over a part s T of the sample (the ZOH integral).
MatrixXd held_input(const MatrixXd& F, const MatrixXd& G, double duration) {
  if (duration <= 0.0) return MatrixXd::Zero(G.rows(), G.cols());
  return zero_order_hold(F, G, duration).Gamma;
}

// Golden-section search for the minimum of a unimodal f on [a, b] to the
// absolute width `width`; returns the argument, f there in *value.
double golden_minimum(const std::function<double(double)>& f, double a, double b, double width, double* value) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > width) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - ratio * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + ratio * (b - a), fd = f(d);
    }
  }
  *value = std::min(fc, fd);
  return fc < fd ? c : d;
}

// mu over diagonal complex scalar blocks: for two blocks the D-scaled bound
// min_d sigma_max(diag(d, 1) M diag(1/d, 1)), exact there and convex in log d.
double diagonal_mu(const MatrixXcd& M) {
  if (M.rows() == 1) return std::abs(M(0, 0));
  assert(M.rows() == 2);
  const auto sigma = [&](double log_d) {
    MatrixXcd S = M;
    S(0, 1) *= std::exp(log_d);
    S(1, 0) /= std::exp(log_d);
    return Eigen::JacobiSVD<MatrixXcd>(S).singularValues()(0);
  };
  double mu = 0.0;
  golden_minimum(sigma, -30.0, 30.0, 1e-6, &mu);
  return mu;
}

// bisect_stability for ends whose answers the caller has (from's is
// `from_answer`, to's the other), each an eigenvalue problem not to solve again.
Bracket bisect_known_change(const std::function<bool(double)>& stable, double from, double to, bool from_answer,
                            double tol) {
  double a = from, b = to;
  while (std::abs(b - a) > tol * std::max(std::abs(a), std::abs(b))) {
    const double c = 0.5 * (a + b);
    (stable(c) == from_answer ? a : b) = c;
  }
  return Bracket{a, b};
}

}  // namespace

ZeroOrderHold zero_order_hold(const MatrixXd& F, const MatrixXd& G, double T) {
  if (!(T > 0.0)) throw std::invalid_argument(fmt::format("zero_order_hold: sample time {} is not positive", T));
  const Eigen::Index n = F.rows(), m = G.cols();
  MatrixXd block = MatrixXd::Zero(n + m, n + m);
  block.topLeftCorner(n, n) = F * T;
  block.topRightCorner(n, m) = G * T;
  const MatrixXd E = block.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

double spectral_radius(const MatrixXd& A) {
  if (A.size() == 0) return 0.0;
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

double spectral_abscissa(const MatrixXd& A) {
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

BrokenLoop break_loop(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, int channel, double T) {
  if (channel < 0 || channel >= Gamma.cols()) {
    throw std::invalid_argument(fmt::format("break_loop: channel {} is not an input of the {}-input loop", channel,
                                            Gamma.cols()));
  }
  BrokenLoop loop{Phi, Gamma.col(channel), K.row(channel), T};
  for (Eigen::Index i = 0; i < Gamma.cols(); ++i) {
    if (i != channel) loop.A += Gamma.col(i) * K.row(i);
  }
  return loop;
}

Complex loop_response(const BrokenLoop& loop, double omega) {
  const Eigen::Index n = loop.A.rows();
  const Complex z = std::polar(1.0, omega * loop.T);
  const MatrixXcd M = z * MatrixXcd::Identity(n, n) - loop.A.cast<Complex>();
  return -(loop.C.cast<Complex>() * M.partialPivLu().solve(loop.B.cast<Complex>()))(0, 0);
}

MatrixXcd loop_response(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, double T, double omega) {
  const Eigen::Index n = Phi.rows();
  const Complex z = std::polar(1.0, omega * T);
  const MatrixXcd M = z * MatrixXcd::Identity(n, n) - Phi.cast<Complex>();
  return -K.cast<Complex>() * M.partialPivLu().solve(Gamma.cast<Complex>());
}

std::vector<double> frequency_grid(double omega_min, double T, int per_decade) {
  const double nyquist = pi / T;
  std::vector<double> grid;
  const double decades = std::log10(nyquist / omega_min);
  const int count = std::max(2, static_cast<int>(std::ceil(decades * per_decade)) + 1);
  grid.reserve(count);
  for (int i = 0; i < count - 1; ++i) grid.push_back(omega_min * std::pow(10.0, decades * i / (count - 1)));
  grid.push_back(nyquist);
  return grid;
}

LoopMargins loop_margins(const BrokenLoop& loop, double omega_min, int per_decade) {
  LoopMargins margins;
  const auto grid = frequency_grid(omega_min, loop.T, per_decade);
  const auto magnitude_excess = [&](double w) { return std::abs(loop_response(loop, w)) - 1.0; };
  const auto imaginary = [&](double w) { return loop_response(loop, w).imag(); };
  const auto add_phase_crossover = [&](double w) {
    const Complex L = loop_response(loop, w);
    if (L.real() < 0.0) margins.phase_crossovers.push_back({w, 1.0 / std::abs(L)});
  };
  // At omega = 0 (z = 1) L is real, unless the loop has a pole there.
  const Complex at_zero = loop_response(loop, 0.0);
  if (std::isfinite(at_zero.real()) && std::abs(at_zero) < 1e12) add_phase_crossover(0.0);
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    const double a = grid[i], b = grid[i + 1];
    if ((magnitude_excess(a) < 0.0) != (magnitude_excess(b) < 0.0)) {
      const double w = refine_root(magnitude_excess, a, b);
      const double phase = std::arg(loop_response(loop, w));
      const double lag = wrap_to_two_pi(pi + phase);
      margins.gain_crossovers.push_back({w, (lag > pi ? lag - 2.0 * pi : lag) * 180.0 / pi, lag / w});
    }
    // At the Nyquist frequency L is real: that end is handled below.
    if (i + 2 < grid.size() && (imaginary(a) < 0.0) != (imaginary(b) < 0.0)) {
      add_phase_crossover(refine_root(imaginary, a, b));
    }
  }
  add_phase_crossover(grid.back());
  for (const PhaseCrossover& p : margins.phase_crossovers) {
    if (p.gain_factor < 1.0) margins.gain_margin_lower = std::max(margins.gain_margin_lower, p.gain_factor);
    if (p.gain_factor > 1.0 && (!margins.gain_margin_upper || p.gain_factor < *margins.gain_margin_upper)) {
      margins.gain_margin_upper = p.gain_factor;
    }
  }
  for (const GainCrossover& c : margins.gain_crossovers) {
    if (!margins.phase_margin_deg || std::abs(c.phase_margin_deg) < std::abs(*margins.phase_margin_deg)) {
      margins.phase_margin_deg = c.phase_margin_deg;
    }
    if (!margins.delay_margin_s || c.delay_s < *margins.delay_margin_s) margins.delay_margin_s = c.delay_s;
  }
  return margins;
}

GainRange stable_gain_range(const BrokenLoop& loop, double k_max, int scan_points, double tol) {
  const auto stable = [&](double k) { return spectral_radius(loop.A + k * loop.B * loop.C) < 1.0; };
  assert(stable(1.0));
  // Scans outwards from 1 to `end` (geometrically), so that the crossing nearest
  // 1 is the one bisected; the first unstable factor, or nullopt.
  const auto first_unstable = [&](double end) -> std::optional<double> {
    double previous = 1.0;
    for (int i = 1; i <= scan_points; ++i) {
      const double k = std::pow(end, static_cast<double>(i) / scan_points);
      if (!stable(k)) return bisect_known_change(stable, previous, k, true, tol).to_side;
      previous = k;
    }
    if (end < 1.0 && !stable(0.0)) return bisect_known_change(stable, previous, 0.0, true, tol).to_side;
    return std::nullopt;
  };
  return {first_unstable(1.0 / k_max).value_or(0.0), first_unstable(k_max)};
}

MatrixXd sampled_loop_with_input_delay(const MatrixXd& F, const MatrixXd& G, const MatrixXd& K, double T,
                                       int channel, double delay) {
  if (delay < 0.0) throw std::invalid_argument("sampled_loop_with_input_delay: negative delay");
  const Eigen::Index n = F.rows();
  const double samples = delay / T;
  const int whole = static_cast<int>(std::floor(samples));
  const double fraction = samples - whole;
  const ZeroOrderHold hold = zero_order_hold(F, G, T);
  // Past commands of the channel as extra states, u_(k-1) ... u_(k-past); the
  // command u_(k-whole-1) is needed only for a fractional delay.
  const int past = whole + (fraction > 0.0 ? 1 : 0);
  MatrixXd A = MatrixXd::Zero(n + past, n + past);
  A.topLeftCorner(n, n) = hold.Phi;
  for (Eigen::Index i = 0; i < G.cols(); ++i) {
    if (i != channel) A.topLeftCorner(n, n) += hold.Gamma.col(i) * K.row(i);
  }
  const VectorXd g = G.col(channel);
  // u_(k-j) is the current command K xi for j = 0, else the past state j.
  const auto add_command = [&](int j, const VectorXd& column) {
    if (j == 0) {
      A.topLeftCorner(n, n) += column * K.row(channel);
    } else {
      A.block(0, n + j - 1, n, 1) += column;
    }
  };
  add_command(whole, held_input(F, g, (1.0 - fraction) * T));  // over the end of the sample
  if (fraction > 0.0) {
    const MatrixXd decay = (F * ((1.0 - fraction) * T)).exp();
    add_command(whole + 1, decay * held_input(F, g, fraction * T));  // over its start
  }
  if (past == 0) return A;
  A.block(n, 0, 1, n) = K.row(channel);  // u_(k-1) after the step is today's command
  for (int j = 1; j < past; ++j) A(n + j, n + j - 1) = 1.0;
  return A;
}

DiskMargin disk_margin(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, double T, double omega_min,
                       int per_decade) {
  const Eigen::Index m = Gamma.cols();
  const auto mu = [&](double w) {
    const MatrixXcd L = loop_response(Phi, Gamma, K, T, w);
    const MatrixXcd I = MatrixXcd::Identity(m, m);
    const MatrixXcd S = (I + L).partialPivLu().inverse();
    return diagonal_mu(S - 0.5 * I);
  };
  const auto grid = frequency_grid(omega_min, T, per_decade);
  std::size_t peak = 0;
  std::vector<double> values(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    values[i] = mu(grid[i]);
    if (values[i] > values[peak]) peak = i;
  }
  DiskMargin disk;
  double peak_mu = values[peak];
  disk.frequency = grid[peak];
  if (peak > 0 && peak + 1 < grid.size()) {
    const double a = grid[peak - 1], b = grid[peak + 1];
    double refined = 0.0;
    const double at = golden_minimum([&](double w) { return -mu(w); }, a, b, 1e-10 * b, &refined);
    if (-refined > peak_mu) peak_mu = -refined, disk.frequency = at;
  }
  disk.alpha = 1.0 / peak_mu;
  const double half = 0.5 * disk.alpha;
  disk.gain_lower = half < 1.0 ? (1.0 - half) / (1.0 + half) : 0.0;
  if (half < 1.0) disk.gain_upper = (1.0 + half) / (1.0 - half);
  disk.phase_deg = 2.0 * std::atan(half) * 180.0 / pi;
  return disk;
}

std::optional<Bracket> bisect_stability(const std::function<bool(double)>& stable, double from, double to, double tol) {
  const bool from_answer = stable(from);
  if (stable(to) == from_answer) return std::nullopt;
  return bisect_known_change(stable, from, to, from_answer, tol);
}

std::optional<Bracket> nearest_stability_change(const std::function<bool(double)>& stable, double from, double to,
                                                int per_decade, double tol) {
  const bool from_answer = stable(from);
  // In logarithms, since to / from may overflow for a wide range.
  const double decades = std::log10(to) - std::log10(from);
  const int steps = static_cast<int>(std::ceil(std::abs(decades) * per_decade));
  double previous = from;
  for (int k = 1; k <= steps; ++k) {
    const double point = k == steps ? to : from * std::pow(10.0, decades * k / steps);
    if (stable(point) != from_answer) return bisect_known_change(stable, previous, point, from_answer, tol);
    previous = point;
  }
  return std::nullopt;
}

FreeFlightLaw free_flight_law(const LinearModel& linear, const TrackingGains& gains) {
  const double V = linear.V;
  const Matrix2& a = linear.a;
  // Rows: demanded z'' and theta'' as functions of x = [z, theta, w, q].
  MatrixXd demand(2, 4);
  demand << -gains.k110, gains.k111 * V, -gains.k111 - a(0, 0), -(a(0, 1) - V),
      0.0, -gains.k220, -a(1, 0), -gains.k221 - a(1, 1);
  FreeFlightLaw law;
  const Matrix2 b_inverse = linear.b.inverse();
  law.K_x = b_inverse * demand;
  law.reference_gain = b_inverse;
  law.trim = -b_inverse * linear.gv;
  return law;
}

ActuatedPlant actuated_plant(const LinearModel& linear, const Eigen::Vector2d& bandwidths) {
  ActuatedPlant plant{MatrixXd::Zero(6, 6), MatrixXd::Zero(6, 2)};
  plant.F.topLeftCorner(4, 4) = linear.A;
  plant.F.topRightCorner(4, 2) = linear.B;
  plant.F.bottomRightCorner(2, 2) = -bandwidths.asDiagonal().toDenseMatrix();
  plant.G.bottomRows(2) = bandwidths.asDiagonal().toDenseMatrix();
  return plant;
}

namespace {

MatrixXd state_feedback(const FreeFlightLaw& law) {
  MatrixXd K = MatrixXd::Zero(2, 6);
  K.leftCols(4) = law.K_x;
  return K;
}

}  // namespace

bool sampled_loop_stable(const LinearModel& linear, const TrackingGains& gains, const Eigen::Vector2d& bandwidths,
                         double sample_time) {
  const ActuatedPlant plant = actuated_plant(linear, bandwidths);
  const ZeroOrderHold hold = zero_order_hold(plant.F, plant.G, sample_time);
  return spectral_radius(hold.Phi + hold.Gamma * state_feedback(free_flight_law(linear, gains))) < 1.0;
}

LoopAnalysis analyze_loop(const LinearModel& linear, const TrackingGains& gains, const LoopSettings& settings) {
  const double T = settings.sample_time;
  if (!(settings.bandwidths.minCoeff() > 0.0) || !(T > 0.0)) {
    throw std::invalid_argument("analyze_loop: bandwidths and sample time must be positive");
  }
  LoopAnalysis loop;
  loop.settings = settings;
  loop.law = free_flight_law(linear, gains);
  loop.plant = actuated_plant(linear, settings.bandwidths);
  loop.hold = zero_order_hold(loop.plant.F, loop.plant.G, T);
  loop.K = state_feedback(loop.law);
  loop.closed_loop = loop.hold.Phi + loop.hold.Gamma * loop.K;
  loop.eigenvalues = sorted_eigenvalues(loop.closed_loop);
  for (const Complex& z : loop.eigenvalues) loop.equivalent_s.push_back(std::log(z) / T);
  loop.continuous_eigenvalues = sorted_eigenvalues(loop.plant.F + loop.plant.G * loop.K);
  loop.spectral_radius = spectral_radius(loop.closed_loop);
  loop.stable = loop.spectral_radius < 1.0;
  if (loop.stable) {
    for (int channel = 0; channel < 2; ++channel) {
      const BrokenLoop broken = break_loop(loop.hold.Phi, loop.hold.Gamma, loop.K, channel, T);
      loop.margins.push_back({channel == 0 ? "fin" : "cavitator", loop_margins(broken),
                              disk_margin(broken.A, broken.B, broken.C, T)});
    }
    loop.disk = disk_margin(loop.hold.Phi, loop.hold.Gamma, loop.K, T);
  }

  // From the configured value towards both ends of the range: a faster actuator
  // is not always safer (a faster cavitator alone loses the paper's loop).
  const auto boundary = [&](std::string parameter, double configured, double low, double high,
                            const std::function<bool(double)>& stable) {
    LoopBoundary b{std::move(parameter), configured, stable(configured), {}, {}};
    const auto search = [&](double end, bool end_is_low) {
      StabilitySearch side{end, std::nullopt, std::nullopt, ""};
      if (end == configured) {
        side.reason = fmt::format("nothing to search: the range ends at the configured {:g}", end);
      } else if (end_is_low ? end > configured : end < configured) {
        side.reason = fmt::format("nothing to search: the range ends at {:g}, on the other side of {:g}", end,
                                  configured);
      } else if (const auto bracket = nearest_stability_change(stable, configured, end)) {
        side.value = b.start_stable ? bracket->from_side : bracket->to_side;
        side.unstable_side = b.start_stable ? bracket->to_side : bracket->from_side;
      } else {
        side.reason = fmt::format("the loop is {} from {:g} to {:g}", b.start_stable ? "stable" : "unstable",
                                  configured, end);
      }
      return side;
    };
    b.down = search(low, true);
    b.up = search(high, false);
    loop.boundaries.push_back(std::move(b));
  };
  const Eigen::Vector2d& w = settings.bandwidths;
  const double w_low = settings.bandwidth_from, w_high = settings.bandwidth_to;
  boundary("bandwidth", std::min(w[0], w[1]), w_low, w_high,
           [&](double x) { return sampled_loop_stable(linear, gains, {x, x}, T); });
  boundary("fin_bandwidth", w[0], w_low, w_high,
           [&](double x) { return sampled_loop_stable(linear, gains, {x, w[1]}, T); });
  boundary("cavitator_bandwidth", w[1], w_low, w_high,
           [&](double x) { return sampled_loop_stable(linear, gains, {w[0], x}, T); });
  boundary("sample_time", T, settings.sample_time_from, settings.sample_time_to,
           [&](double x) { return sampled_loop_stable(linear, gains, w, x); });
  return loop;
}

std::vector<BodePoint> bode_points(const LoopAnalysis& analysis, double omega_min, int per_decade) {
  const double T = analysis.settings.sample_time;
  const BrokenLoop fin = break_loop(analysis.hold.Phi, analysis.hold.Gamma, analysis.K, 0, T);
  const BrokenLoop cavitator = break_loop(analysis.hold.Phi, analysis.hold.Gamma, analysis.K, 1, T);
  std::vector<BodePoint> points;
  for (double w : frequency_grid(omega_min, T, per_decade)) {
    points.push_back({w, loop_response(fin, w), loop_response(cavitator, w)});
  }
  return points;
}

BodeColumns bode_columns(const std::vector<BodePoint>& points) {
  BodeColumns out;
  for (auto& column : out.columns) column.reserve(points.size());
  double phase[2] = {0.0, 0.0}, previous[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Complex values[2] = {points[i].fin, points[i].cavitator};
    out.columns[0].push_back(points[i].frequency);
    for (int c = 0; c < 2; ++c) {
      const double raw = std::arg(values[c]);
      // Unwrap: add the step to the previous raw angle, taken in (-pi, pi].
      phase[c] = i == 0 ? raw : phase[c] + std::remainder(raw - previous[c], 2.0 * pi);
      previous[c] = raw;
      out.columns[1 + 2 * c].push_back(20.0 * std::log10(std::abs(values[c])));
      out.columns[2 + 2 * c].push_back(phase[c] * 180.0 / pi);
    }
  }
  return out;
}

std::string bode_csv_header() { return fmt::format("{}", fmt::join(BodeColumns::names, ",")); }

std::string bode_csv(const std::vector<BodePoint>& points) {
  const BodeColumns bode = bode_columns(points);
  std::string out = bode_csv_header() + '\n';
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t c = 0; c < bode.columns.size(); ++c) {
      out += fmt::format("{}{:.9g}", c == 0 ? "" : ",", bode.columns[c][i]);
    }
    out += '\n';
  }
  return out;
}

DelaySystem planing_loop_system(const LinearModel& linear, const TrackingGains& gains, const PlaningForceGradient& gradient,
                                const Eigen::Vector2d& bandwidths, double tau, double tau_hat, bool compensation) {
  const ActuatedPlant plant = actuated_plant(linear, bandwidths);
  const FreeFlightLaw law = free_flight_law(linear, gains);
  Eigen::Vector4d P = Eigen::Vector4d::Zero();
  P.tail<2>() = linear.pv;
  const Eigen::Vector2d cancel = compensation ? Eigen::Vector2d(linear.b.inverse() * linear.pv) : Eigen::Vector2d::Zero();
  const MatrixXd W = bandwidths.asDiagonal().toDenseMatrix();
  DelaySystem system{plant.F, {MatrixXd::Zero(6, 6), MatrixXd::Zero(6, 6)}, {tau, tau_hat}};
  system.A0.topLeftCorner(4, 4) += P * gradient.d_state.transpose();
  system.A0.bottomLeftCorner(2, 4) = W * (law.K_x - cancel * gradient.d_state.transpose());
  system.A[0].topLeftCorner(4, 4) = P * gradient.d_delayed.transpose();
  system.A[1].bottomLeftCorner(2, 4) = -W * cancel * gradient.d_delayed.transpose();
  return system;
}

PlaningLoopAnalysis analyze_planing_loop(const Vehicle& vehicle, const TrackingGains& gains,
                                         const PlaningLoopSettings& settings) {
  PlaningLoopAnalysis result;
  result.contact = settings.contact;
  result.gradient = planing_force_gradient(vehicle.params, vehicle.cavity.nominal_gap, settings.contact.immersion,
                                           settings.contact.angle);
  result.tau = vehicle.delay;
  const auto system = [&](double delay_error, const Eigen::Vector2d& bandwidths) {
    return planing_loop_system(vehicle.linear, gains, result.gradient, bandwidths, vehicle.delay,
                               vehicle.delay * (1.0 + delay_error), settings.compensation);
  };
  result.tau_hat = vehicle.delay * (1.0 + settings.delay_error);
  result.roots = rightmost_roots(system(settings.delay_error, settings.bandwidths), settings.roots,
                                 settings.collocation_points);
  if (result.roots.empty()) return result;
  result.spectral_abscissa = result.roots.front().real();
  result.stable = result.spectral_abscissa < 0.0;
  for (double delay_error : settings.chart_delay_errors) {
    for (double bandwidth : settings.chart_bandwidths) {
      result.chart.push_back({delay_error, bandwidth,
                              delay_spectral_abscissa(system(delay_error, {bandwidth, bandwidth}),
                                                      settings.collocation_points)});
    }
  }
  return result;
}

}  // namespace supercav
