#pragma once
/// The paper's section IV for a configured vehicle: relative degree in every
/// flight mode, canonical coordinates and invariants, the feedback-linearised
/// closed loop, the extended discrete system with the delayed state, its zero
/// dynamics with respect to the switching output and the Proposition 1 verdict,
/// each checked against the paper's claims (docs/analysis.md).
///
/// Built from the general algorithms of linear_systems.hpp; only the choice of
/// outputs, switching function and coordinates here is specific to the vehicle.

#include "supercav/linear_systems.hpp"
#include "supercav/loop_analysis.hpp"
#include "supercav/planing.hpp"
#include "supercav/scenario.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace supercav {

/// Tolerances of the analysis (both relative; see each use).
struct AnalysisOptions {
  double rank_tolerance = default_rank_tolerance;  ///< every SVD rank and zero decision on matrices
  double lie_tolerance = 1e-6;  ///< zero decisions on finite-difference Lie derivatives
  /// Compute the planing loop's stability chart (136 root computations, about a
  /// second); `supercav analyze` and supercav.analyze do unless told not to.
  bool planing_chart = false;
};

/// The planing contact the planing loop is linearised about, and where it came from.
struct ChosenContact {
  FrozenContact contact;
  std::string source;            ///< "scenario" (analysis.planing_* keys), "paper run" or both
  std::optional<double> time;    ///< s, the run's deepest point (source "run")
  PlaningMode mode = PlaningMode::bottom_planing;  ///< wall of the run's deepest point
};

/// The deepest planing contact of `scenario`'s run (every step recorded); the
/// analysis uses the paper run's:
/// h0 the largest recorded immersion, alpha0 recovered from the planing force
/// there, F_p = -s (V^2/L) phi(h, gap) alpha at the recorded gap. nullopt when
/// the run never planes.
std::optional<ChosenContact> deepest_contact(const Scenario& scenario);

/// Rows of the delay-error axis of the planing chart: -0.8 to 0.8 in steps of 0.1.
std::vector<double> chart_delay_errors();

/// Columns of the bandwidth axis of the planing chart, rad/s.
std::vector<double> chart_bandwidths();

/// A drift vector field x' = f(x).
using VectorField = std::function<VectorXd(const VectorXd&)>;

/// Vector relative degree at x0 of x' = f(x) + G u with constant input vectors
/// g_j (the columns of G) and outputs y = C x (Definition 1, eq. 7): r_i is the
/// smallest r with L_g L_f^(r-1) h_i(x0) != 0. L_f^k h_i is evaluated by nested
/// central differences along f(x), L_g by central differences along g_j, each
/// step moving the state by 1e-5 (1 + ||x||). A value counts as zero when it is at
/// most tol ||c_i|| ||J||^k ||G||, J the central-difference Jacobian of f at x0.
/// Nested differences lose digits per level, so this suits small relative degrees.
RelativeDegree relative_degree_at(const VectorField& f, const MatrixXd& G, const MatrixXd& C, const VectorXd& x0,
                                  double tol);

/// The controller-side planing vector field with u = 0 and the delayed state held
/// as a parameter (paper eqs. 1-4, docs/model.md 3-4):
///   f(x) = A x + [0, 0, gv] + [0, 0, pv] F_p(x; x_delayed, Delta0),
/// F_p at the nominal gap Delta0 (zero in free flight). Its input vectors are the
/// columns of the linear model's B.
VectorField planing_vector_field(const Vehicle& vehicle, const PlantState& x_delayed);

/// A state of the controller-side model together with the delayed state it sees.
struct ModeSample {
  PlantState x;
  PlantState x_delayed;
};

/// Deterministic sample states in one flight mode: 48 combinations of pitch, w, q
/// and two delayed states, with z placed so that the transom offset
/// e = z + L theta - z(t - tau) is 1, 5 or 20 mm beyond the nominal gap (planing)
/// or at -Delta0/2, 0, Delta0/2 (free flight).
std::vector<ModeSample> mode_sample_states(const Vehicle& vehicle, PlaningMode mode);

/// Relative degree of y = [z, theta] in one flight mode, from relative_degree_at
/// on the planing vector field at every sample state of the mode.
struct ModeRelativeDegree {
  PlaningMode mode = PlaningMode::free_flight;
  int samples = 0;
  std::vector<std::optional<int>> orders;  ///< largest r_i over the samples (nullopt: undefined at some sample)
  bool constant = false;                   ///< the same r_i at every sample
  bool defined_everywhere = false;         ///< vector relative degree exists at every sample
  double decoupling_deviation = 0.0;       ///< max over samples of ||D(x) - CAB|| / ||CAB||
  std::string reason;                      ///< first sample where it is undefined, if any
};

/// Samples `mode`; `tol` is the Lie-derivative tolerance of relative_degree_at.
ModeRelativeDegree mode_relative_degree(const Vehicle& vehicle, PlaningMode mode, double tol);

/// Switching function row in x = [z, theta, w, q]: e = [1, L, 0, 0] x - z(t - tau).
RowVectorXd switching_row(const VehicleParams& params);

/// Outer-loop gain on the canonical state x̄ = [z, z', theta, q] (eq. 34):
/// K = [[-k110, -k111, 0, 0], [0, 0, -k220, -k221]], v = K (x̄ - x̄_ref).
MatrixXd tracking_gain_matrix(const TrackingGains& gains);

/// Poles of the two tracking loops, rad/s, each pair sorted by real part.
struct TrackingLoopPoles {
  std::array<std::complex<double>, 2> depth;  ///< roots of s^2 + k111 s + k110 (z)
  std::array<std::complex<double>, 2> pitch;  ///< roots of s^2 + k221 s + k220 (theta)
};

/// Eq. 40 loop by loop.
TrackingLoopPoles tracking_loop_poles(const TrackingGains& gains);

/// Eq. 40: roots of s^2 + k111 s + k110 and s^2 + k221 s + k220 (the printed
/// lambda_3,4 with alpha121, alpha120 read as alpha111, alpha110), sorted.
std::vector<std::complex<double>> tracking_poles(const TrackingGains& gains);

/// The eta rows of T_cd as printed in eq. 26 for input column p of the extended
/// discrete system: e_1^T, e_3^T and [0, b_4, 0, -b_2, 0], where b = B_d e_p
/// (for p = 1 that row is [0, beta41 T, 0, -beta21 T, 0]).
MatrixXd paper_eta_rows(const DiscreteSystem& discrete, int input);

/// How the analysis judged one of the paper's claims.
enum class ClaimStatus { holds, fails, undefined };

/// "holds", "does not hold" or "undefined".
const char* to_string(ClaimStatus status);

/// One claim of the paper and the computed evidence.
struct Claim {
  std::string id;         ///< stable key, e.g. "relative_degree_free"
  std::string statement;  ///< the claim with its equation number
  ClaimStatus status = ClaimStatus::undefined;
  std::string detail;     ///< computed evidence, or why it could not be decided
};

/// Zero dynamics of the extended discrete system for one input column.
struct InputZeroDynamics {
  ZeroDynamics decomposition;                 ///< in the paper's coordinates (eq. 26)
  std::optional<Proposition1Verdict> verdict; ///< when the decomposition is defined
};

/// Everything `supercav analyze` reports for one scenario.
struct VehicleAnalysis {
  std::string name;
  Vehicle vehicle;
  TrackingGains gains;
  AnalysisOptions options;
  MatrixXd A, B, C;  ///< linear part, x = [z, theta, w, q], y = [z, theta]
  std::vector<std::complex<double>> open_loop_eigenvalues;
  int kalman_rank = 0;
  RelativeDegree relative_degree;            ///< linear algorithm (free flight)
  std::vector<ModeRelativeDegree> modes;     ///< nonlinear field: free, bottom, top planing
  CanonicalForm canonical;
  std::vector<ControllabilityInvariant> invariants;
  FeedbackLinearisation linearisation;
  MatrixXd gain_matrix;                                     ///< K of eq. 34
  std::optional<MatrixXd> closed_loop;                      ///< eq. 36, when linearisation is defined
  std::vector<std::complex<double>> closed_loop_eigenvalues;
  std::optional<DiscreteSystem> discrete;                   ///< eqs. 24-25, when linearisation is defined
  std::string discrete_reason;                              ///< why discrete is undefined
  std::vector<InputZeroDynamics> zero_dynamics;             ///< one per input column
  std::optional<LoopAnalysis> loop;                         ///< the sampled free-flight loop as built
  std::string loop_reason;                                  ///< why loop is undefined
  std::optional<ChosenContact> planing_contact;             ///< the linearisation point
  std::optional<PlaningLoopAnalysis> planing_loop;          ///< the planing loop with both delays
  std::string planing_loop_reason;                          ///< why planing_loop is undefined
  std::vector<std::string> loop_caveats;  ///< what the linear loops leave out of the loop the scenario flies
  std::vector<Claim> claims;
};

/// The paper's claims judged on the computed quantities of `analysis` (every
/// field but `claims`): controllability, relative degree in each mode, the
/// canonical form, linearised chains and closed loop (eqs. 9-15, 36, 40), the
/// extended discrete system and, per input column, V*, the shapes of P, Q, R and
/// Proposition 1 (eqs. 25-30).
std::vector<Claim> paper_claims(const VehicleAnalysis& analysis);

/// Runs the whole analysis for `scenario` (sample time discrete.T, default tau).
/// Undefined steps are recorded with their reason; nothing here throws for a
/// valid scenario.
VehicleAnalysis analyze(const Scenario& scenario, const AnalysisOptions& options = {});

/// The analysis as one JSON object: A, B, open_loop_eigenvalues, kalman_rank,
/// relative_degree, decoupling_matrix, Tc, Ac, Bc, alpha, closed_loop_matrix,
/// closed_loop_eigenvalues, discrete {T, Ad, Bd, Cd, zero_dynamics}, claims and
/// undefined (key -> reason). Matrices are lists of rows, eigenvalues [re, im];
/// an undefined quantity is null and its reason is under "undefined".
nlohmann::ordered_json to_json(const VehicleAnalysis& analysis);

/// to_json's tree, but with every matrix and eigenvalue list as one binary
/// leaf that keeps its shape and every bit (array_of reads it): for callers
/// that want arrays rather than lists of numbers, such as the Python bindings.
nlohmann::ordered_json to_typed_json(const VehicleAnalysis& analysis);

/// A matrix or an eigenvalue list of to_typed_json.
using AnalysisArray = std::variant<MatrixXd, std::vector<std::complex<double>>>;

/// The array a binary leaf of to_typed_json holds; throws std::invalid_argument
/// for any other binary value.
AnalysisArray array_of(const nlohmann::ordered_json::binary_t& leaf);

/// to_typed_json's tree with each binary leaf spelled in JSON (a matrix as a
/// list of rows, eigenvalues as [re, im] pairs): to_json.
nlohmann::ordered_json plain_json(const nlohmann::ordered_json& typed);

/// to_json(analyze(scenario, options)): what `supercav analyze --json` prints.
nlohmann::ordered_json analysis_json(const Scenario& scenario, const AnalysisOptions& options = {});

/// The readable report printed by `supercav analyze`.
std::string format_report(const VehicleAnalysis& analysis);

}  // namespace supercav
