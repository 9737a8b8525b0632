#pragma once
/// The free-flight loop as it is built: the paper's controller, sampled with a
/// zero-order hold, around the vehicle and its first-order actuators
/// (docs/analysis.md, "The loop as built"). General sampled-data algorithms over
/// Eigen matrices first (zero-order hold, broken loops, frequency responses,
/// gain, phase, delay and disk margins, bisection of a stability boundary), then
/// the vehicle's loop assembled from them.

#include "supercav/controller.hpp"
#include "supercav/delay_spectrum.hpp"
#include "supercav/planing.hpp"
#include "supercav/vehicle.hpp"

#include <Eigen/Core>

#include <array>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------------------
// Sampled-data algorithms

/// Exact zero-order-hold discretisation of xi' = F xi + G u over one sample T (s)
/// with u held: Phi = e^(F T), Gamma = int_0^T e^(F s) ds G, both read from the
/// block exponential exp([[F, G], [0, 0]] T) = [[Phi, Gamma], [0, I]].
struct ZeroOrderHold {
  MatrixXd Phi;    ///< n x n
  MatrixXd Gamma;  ///< n x m
};

/// ZOH discretisation of (F, G) over T > 0 (Eigen's matrix exponential).
ZeroOrderHold zero_order_hold(const MatrixXd& F, const MatrixXd& G, double T);

/// Largest |lambda| over the eigenvalues of a square matrix (0 for an empty one).
double spectral_radius(const MatrixXd& A);

/// Largest real part over the eigenvalues of a square matrix.
double spectral_abscissa(const MatrixXd& A);

/// A single-input single-output discrete system x+ = A x + B r, y = C x: a loop
/// broken at one input, with the loop transfer L(z) = -C (zI - A)^-1 B, so that
/// closing it (r = y) gives 1 + L(z) = 0 as the characteristic equation.
struct BrokenLoop {
  MatrixXd A;  ///< n x n: the loop with every other input closed
  MatrixXd B;  ///< n x 1: the broken input
  MatrixXd C;  ///< 1 x n: the controller's output on that channel
  double T;    ///< sample time, s
};

/// The sampled loop xi+ = Phi xi + Gamma u, u = K xi broken at input `channel`:
/// A = Phi + sum over the other channels i of Gamma e_i e_i^T K, B = Gamma e_channel,
/// C = e_channel^T K. Throws std::invalid_argument for a channel outside [0, m).
BrokenLoop break_loop(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, int channel, double T);

/// L(e^(j omega T)) = -C (e^(j omega T) I - A)^-1 B at omega (rad/s).
std::complex<double> loop_response(const BrokenLoop& loop, double omega);

/// The m x m loop broken at every input, L(e^(j omega T)) = -K (e^(j omega T) I - Phi)^-1 Gamma.
MatrixXcd loop_response(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, double T, double omega);

/// Log-spaced frequencies from omega_min to the Nyquist frequency pi/T (included),
/// `per_decade` points per decade.
std::vector<double> frequency_grid(double omega_min, double T, int per_decade);

/// Where |L| = 1: the phase margin there, 180 deg + arg L in (-180, 180], and the
/// delay that would close the gap, phi / omega with phi = pi + arg L wrapped into
/// [0, 2 pi).
struct GainCrossover {
  double frequency;         ///< rad/s
  double phase_margin_deg;  ///< deg
  double delay_s;           ///< s
};

/// Where L is real and negative (arg L = 180 deg), including omega = 0 and pi/T,
/// where L is real: a gain factor 1/|L| puts the loop on -1.
struct PhaseCrossover {
  double frequency;    ///< rad/s
  double gain_factor;  ///< 1/|L|
};

/// Classical margins of one broken loop (closed loop assumed stable):
/// gain_margin_lower/upper are the factors k nearest 1 (below and above) at which
/// 1 + k L crosses -1, i.e. the gain range (lower, upper) of a stable loop;
/// lower 0 means none below 1, upper nullopt none above (infinite). The phase
/// margin is the smallest |PM| over the gain crossovers, the delay margin the
/// smallest delay_s (nullopt without a crossover). A delay d in the loop is
/// e^(-j omega d), exact for whole samples and within O((omega T)^2) otherwise.
struct LoopMargins {
  double gain_margin_lower = 0.0;
  std::optional<double> gain_margin_upper;
  std::optional<double> phase_margin_deg;
  std::optional<double> delay_margin_s;
  std::vector<GainCrossover> gain_crossovers;
  std::vector<PhaseCrossover> phase_crossovers;
};

/// Margins of `loop` from a frequency sweep: the grid of frequency_grid(omega_min,
/// T, per_decade), each sign change of |L| - 1 or of Im L (with Re L < 0)
/// refined by bisection to 1e-12 relative in omega.
LoopMargins loop_margins(const BrokenLoop& loop, double omega_min = 1e-2, int per_decade = 400);

/// The gain range of `loop` by eigenvalues (the second route): the largest k in
/// [0, 1) and the smallest in (1, k_max] at which rho(A + k B C) reaches 1, each by
/// bisection to relative `tol` on a scan of `scan_points` log-spaced factors;
/// 0 and nullopt when none. Assumes rho(A + B C) < 1.
struct GainRange {
  double lower = 0.0;
  std::optional<double> upper;
};
GainRange stable_gain_range(const BrokenLoop& loop, double k_max = 1e3, int scan_points = 400, double tol = 1e-10);

/// The sampled loop with a pure delay d >= 0 (s) on the held command of input
/// `channel`, discretised exactly: with d = (j + f) T, 0 <= f < 1, the delayed
/// held signal is u_(k-j-1) on the first f T of the sample and u_(k-j) after it, so
///   xi+ = Phi xi + Gamma_other u_k + e^(F (1-f) T) Gamma_f u_(k-j-1) + Gamma_(1-f) u_(k-j),
/// Gamma_s = int_0^(sT) e^(F r) dr G e_channel, with j + 1 past commands of that
/// channel as extra states. Returns the square closed-loop matrix for u = K xi.
MatrixXd sampled_loop_with_input_delay(const MatrixXd& F, const MatrixXd& G, const MatrixXd& K, double T,
                                       int channel, double delay);

/// Disk margin (Seiler, Packard, Gahinet 2020, balanced skew sigma = 0): the loop
/// stays stable for every input gain f = (1 + delta/2)/(1 - delta/2), |delta| < alpha,
/// alpha = 1 / max_omega mu(S - I/2), S = (I + L)^-1; with independent f per input
/// (m inputs) mu is over diagonal complex perturbations, computed as the D-scaled
/// bound min_D sigma_max(D (S - I/2) D^-1), which is exact for up to three scalar
/// blocks. The disk gives the gain range [(1 - alpha/2)/(1 + alpha/2),
/// (1 + alpha/2)/(1 - alpha/2)] (upper infinite for alpha >= 2) and the phase
/// margin 2 atan(alpha/2), both holding in every input at once.
struct DiskMargin {
  double alpha = 0.0;
  double gain_lower = 1.0;
  std::optional<double> gain_upper;
  double phase_deg = 0.0;
  double frequency = 0.0;  ///< rad/s where mu peaks
};

/// The disk margin of the sampled loop (Phi, Gamma, K) over frequency_grid(omega_min,
/// T, per_decade), the peak refined by golden-section search.
DiskMargin disk_margin(const MatrixXd& Phi, const MatrixXd& Gamma, const MatrixXd& K, double T,
                       double omega_min = 1e-2, int per_decade = 400);

/// Bisection of a stability boundary in [from, to] where stable(from) != stable(to):
/// returns the bracket [a, b] (a nearer `from`) with |b - a| <= tol |b| and
/// stable(a) == stable(from). nullopt when both ends give the same answer.
struct Bracket {
  double from_side;  ///< last value with stable(from)'s answer
  double to_side;    ///< first value with stable(to)'s answer
};
std::optional<Bracket> bisect_stability(const std::function<bool(double)>& stable, double from, double to,
                                       double tol = 1e-6);

/// The change of stability nearest `from` on the way to `to` (both positive):
/// a geometric scan of `per_decade` points a decade finds the first point whose
/// answer differs from stable(from), and a bisection refines that step (every
/// value is asked once).
/// nullopt when every point agrees with `from`. Unlike one bisection of the
/// whole range, it does not jump over a window of the other answer wider than
/// a step, nor report a change beyond a nearer one.
std::optional<Bracket> nearest_stability_change(const std::function<bool(double)>& stable, double from, double to,
                                                int per_decade = 20, double tol = 1e-6);

// ---------------------------------------------------------------------------
// The vehicle's loop

/// The paper's law in free flight (F_hat = 0) is affine in the state:
///   u = K_x x + b^-1 (r(t) - gv),  K_x = b^-1 (K T_c - E A_c T_c),
/// r = [z''_ref + k110 z_ref + k111 z'_ref, theta''_ref + k220 theta_ref + k221 q_ref],
/// where E A_c T_c x = [a11 w + (a12 - V) q, a21 w + a22 q] are the accelerations the
/// law cancels and K the outer-loop gain of eq. 34. The affine part (reference and
/// trim -b^-1 gv) drives the loop but leaves its eigenvalues alone.
struct FreeFlightLaw {
  MatrixXd K_x;            ///< 2 x 4, rad per state unit
  MatrixXd reference_gain; ///< 2 x 2, b^-1
  VectorXd trim;           ///< 2, -b^-1 gv (rad): the level-flight trim
};
FreeFlightLaw free_flight_law(const LinearModel& linear, const TrackingGains& gains);

/// Vehicle and actuators, xi = [z, theta, w, q, delta_f, delta_c]:
///   xi' = F xi + G u_cmd,  F = [[A, B], [0, -W]],  G = [0; W],  W = diag(bandwidths).
struct ActuatedPlant {
  MatrixXd F;  ///< 6 x 6
  MatrixXd G;  ///< 6 x 2
};
ActuatedPlant actuated_plant(const LinearModel& linear, const Eigen::Vector2d& bandwidths);

/// What the loop analysis needs besides the vehicle: the settings the scenario
/// configures, and the bisection ranges of loop.boundaries.
struct LoopSettings {
  Eigen::Vector2d bandwidths{200.0, 200.0};  ///< fin, cavitator actuator bandwidth, rad/s
  double sample_time = 1e-4;                 ///< controller sample time, s
  double bandwidth_from = 1.0;               ///< ends of the bandwidth bisections, rad/s
  double bandwidth_to = 1e4;
  double sample_time_from = 1e-6;            ///< ends of the sample-time bisection, s
  double sample_time_to = 0.1;
};

/// The search of a LoopBoundary towards one end of its range.
struct StabilitySearch {
  double to = 0.0;                      ///< the end searched towards from LoopBoundary::start
  std::optional<double> value;          ///< the stable end of the final bracket of the nearest change
  std::optional<double> unstable_side;  ///< its unstable end
  std::string reason;                   ///< when value is empty
};

/// The stability changes nearest the configured value of one setting, the
/// others as configured, on both sides (for "bandwidth", both channels at the
/// slower configured one, which is the configured loop only when they are alike): `down` towards the range's lower end
/// (bandwidth_from, sample_time_from), `up` towards its upper end. For a stable
/// loop, down.value of a bandwidth is the slowest stable actuator and up.value
/// the fastest; up.value of the sample time is the longest stable sample.
/// ("bandwidth" moves both channels together, from the slower of the two.)
struct LoopBoundary {
  std::string parameter;   ///< "bandwidth", "fin_bandwidth", "cavitator_bandwidth", "sample_time"
  double start = 0.0;        ///< the value both searches start from
  bool start_stable = false;  ///< whether the loop is stable there
  StabilitySearch down, up;
};

/// Margins for one input with the other closed, and its own disk margin.
struct InputMargins {
  std::string input;  ///< "fin" or "cavitator"
  LoopMargins classical;
  DiskMargin disk;
};

/// The analysed loop. The controller is sampled (even at T = dt), so the loop
/// is the discrete one, xi_(k+1) = (Phi + Gamma [K_x 0]) xi_k + Gamma u_ff,k;
/// `continuous` is its limit T -> 0 for comparison.
struct LoopAnalysis {
  LoopSettings settings;
  FreeFlightLaw law;
  ActuatedPlant plant;
  ZeroOrderHold hold;
  MatrixXd K;                 ///< 2 x 6, [K_x, 0]
  MatrixXd closed_loop;       ///< Phi + Gamma K
  std::vector<std::complex<double>> eigenvalues;             ///< of closed_loop (z plane)
  std::vector<std::complex<double>> equivalent_s;            ///< log(z) / T
  std::vector<std::complex<double>> continuous_eigenvalues;  ///< of F + G K
  double spectral_radius = 0.0;
  bool stable = false;
  std::vector<InputMargins> margins;  ///< fin, cavitator (empty when not stable)
  std::optional<DiskMargin> disk;     ///< both inputs at once (when stable)
  std::vector<LoopBoundary> boundaries;
};

/// Stability of the sampled loop for given bandwidths and sample time.
bool sampled_loop_stable(const LinearModel& linear, const TrackingGains& gains, const Eigen::Vector2d& bandwidths,
                         double sample_time);

/// Builds and analyses the loop; throws std::invalid_argument for settings that
/// are not positive (scenario validation reports them with their key first).
LoopAnalysis analyze_loop(const LinearModel& linear, const TrackingGains& gains, const LoopSettings& settings);

/// One row of the broken-loop frequency response of both inputs.
struct BodePoint {
  double frequency;  ///< rad/s
  std::complex<double> fin, cavitator;
};

/// L_fin and L_cavitator of `analysis` on frequency_grid(omega_min, T, per_decade).
std::vector<BodePoint> bode_points(const LoopAnalysis& analysis, double omega_min = 1e-1, int per_decade = 50);

/// The responses of bode_points as named columns: magnitudes in dB, phases in
/// degrees unwrapped along frequency.
struct BodeColumns {
  static constexpr std::array<std::string_view, 5> names = {
      "frequency_rad_s", "fin_magnitude_db", "fin_phase_deg", "cavitator_magnitude_db", "cavitator_phase_deg"};
  std::array<std::vector<double>, names.size()> columns;
};

BodeColumns bode_columns(const std::vector<BodePoint>& points);

/// bode_columns as CSV, a header of the names and 9 significant digits.
std::string bode_csv(const std::vector<BodePoint>& points);
/// The first line of bode_csv.
std::string bode_csv_header();

// ---------------------------------------------------------------------------
// Planing with a delay

/// A frozen planing contact: immersion h0 (m, > 0) and planing angle alpha0 (rad,
/// in the contact's own sign, alpha = s alpha_g: positive presses into the wall).
struct FrozenContact {
  double immersion = 0.0;
  double angle = 0.0;
};

/// The paper's loop with actuators linearised about a frozen contact: the plant's
/// planing force reads x(t - tau), the controller's estimate x(t - tau_hat), both
/// linearised by the same gradient (the controller is taken as continuous: its
/// sample is far below tau). With xi = [x; delta], P = [0, 0, pv], W = diag(bandwidths):
///   xi' = A0 xi + A1 xi(t - tau) + A2 xi(t - tau_hat),
///   A0 = [[A + P g, B], [W (K_x - c b^-1 pv g), -W]],
///   A1 = [[P g_d, 0], [0, 0]],  A2 = [[0, 0], [-c W b^-1 pv g_d, 0]],
/// with g, g_d the gradient's d_state and d_delayed as rows,
/// c = 1 with the planing compensation, 0 without. With tau_hat = tau and
/// infinitely fast actuators the delayed terms cancel exactly.
DelaySystem planing_loop_system(const LinearModel& linear, const TrackingGains& gains, const PlaningForceGradient& gradient,
                                const Eigen::Vector2d& bandwidths, double tau, double tau_hat, bool compensation);

/// Settings of the planing-loop analysis and its stability chart.
struct PlaningLoopSettings {
  FrozenContact contact;
  double delay_error = 0.0;                   ///< tau_hat = tau (1 + delay_error)
  bool compensation = true;
  Eigen::Vector2d bandwidths{200.0, 200.0};   ///< fin, cavitator, rad/s
  std::vector<double> chart_delay_errors;     ///< chart rows
  std::vector<double> chart_bandwidths;       ///< chart columns (both channels), rad/s
  int collocation_points = 32;                ///< N of discretised_generator
  int roots = 8;                              ///< rightmost roots reported
};

/// One point of the chart: the spectral abscissa (1/s) at a delay error and a
/// common actuator bandwidth.
struct PlaningChartPoint {
  double delay_error;
  double bandwidth;
  double spectral_abscissa;
};

/// The analysed planing loop.
struct PlaningLoopAnalysis {
  FrozenContact contact;
  PlaningForceGradient gradient;
  double tau = 0.0, tau_hat = 0.0;              ///< s
  std::vector<std::complex<double>> roots;      ///< rightmost, by decreasing real part
  double spectral_abscissa = 0.0;               ///< 1/s
  bool stable = false;
  std::vector<PlaningChartPoint> chart;
};

/// Roots and chart for the vehicle at its nominal gap; no roots (and no chart)
/// when none converged. Throws std::invalid_argument for a contact with h0 <= 0
/// (scenario validation names the key first).
PlaningLoopAnalysis analyze_planing_loop(const Vehicle& vehicle, const TrackingGains& gains,
                                         const PlaningLoopSettings& settings);

}  // namespace supercav
