#pragma once
/// The controller interface and what a controller is built from (docs/control.md).

#include "supercav/dynamics.hpp"
#include "supercav/field_problem.hpp"
#include "supercav/reference.hpp"
#include "supercav/vehicle.hpp"

#include <optional>
#include <stdexcept>
#include <string>

namespace supercav {

/// What a controller measures at a sample: the plant state and the actuators'
/// positions (deflection sensors; the paper's controller does not use them).
struct Measurement {
  PlantState x;      ///< [z, theta, w, q]
  Deflection delta;  ///< [delta_f, delta_c], rad
};

/// A sampled controller. The simulator calls `compute` at t = 0, Ts, 2 Ts, ...
/// and holds the command until the next call.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Commanded deflections [delta_f, delta_c] (rad) for the measurement taken at
  /// t, with `reference` the manoeuvre at t (the values the run records as z_ref
  /// and theta_ref; the simulator works it out once for the record and the
  /// controller). Throws ControllerFailure when it cannot give a command.
  virtual Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) = 0;
  /// Forgets everything from a previous run.
  virtual void reset() = 0;
};

/// A controller that cannot give a command (an optimisation that failed, say):
/// the simulator ends the run there as a result (diverged, with what() as the
/// stop reason), not as an error.
class ControllerFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Pole-placement gains of the tracking loop (paper eq. 34): closed-loop
/// characteristic polynomials s^2 + k111 s + k110 (depth) and s^2 + k221 s + k220 (pitch).
struct TrackingGains {
  double k110 = 40000.0;  ///< 1/s^2
  double k111 = 400.0;    ///< 1/s
  double k220 = 90000.0;  ///< 1/s^2
  double k221 = 600.0;    ///< 1/s
};

/// Settings of the receding-horizon controller (scenario table
/// [controller.receding_horizon]). The cost is an integral over the horizon,
///
///   J = sum_k h [w_z (z_k - z_ref)^2 + w_theta (theta_k - theta_ref)^2
///                + w_u |u_k - u_ref|^2 + w_r |delta'_k|^2] + terminal + w_s s^2,
///
/// so the weights do not depend on the prediction step h.
struct RecedingHorizonParams {
  double horizon = 0.12;          ///< prediction horizon T, s (>= one prediction step)
  double prediction_step = 0.003; ///< h, s: the prediction's time step (<= the assumed delay)
  int move_steps = 4;             ///< prediction steps per free input move (move blocking)
  double solve_interval = 0.001;  ///< s between optimisations, a multiple of the sample time
  double depth_weight = 1e6;      ///< w_z, 1/(m^2 s)
  double pitch_weight = 1e5;      ///< w_theta, 1/(rad^2 s)
  double input_weight = 1.0;      ///< w_u on the deviation from the reference's feedforward, 1/(rad^2 s)
  double rate_weight = 1e-4;      ///< w_r on the deflection rates, s/rad^2
  double immersion_limit = 0.025; ///< h_max, m: soft limit on the predicted immersion
  double immersion_weight = 1e9;  ///< w_s on the immersion slack, 1/m^2

  /// The first setting out of range ("controller.receding_horizon.*") for the
  /// assumed delay tau_hat and the controller's sample time, both s: positive
  /// steps, a horizon of at least one step, h <= tau_hat, a solve interval that is
  /// a multiple of the sample time, positive weights (rate_weight >= 0).
  std::optional<FieldProblem> validate(double assumed_delay, double sample_time) const;
};

/// Scenario section [controller].
struct ControllerParams {
  std::string type = "feedback_linearizing";  ///< which controller (controller_types())
  double delay_error = 0.0;            ///< the controller assumes tau_hat = tau (1 + delay_error)
  std::optional<double> sample_time;   ///< s, a multiple of dt; unset means dt
  bool planing_compensation = true;    ///< feedback_linearizing: false forces the planing estimate to zero
  TrackingGains gains;                 ///< feedback_linearizing: pole placement
  RecedingHorizonParams receding_horizon;  ///< receding_horizon: docs/control.md

  /// The first setting out of range ("controller.*"): a known type,
  /// delay_error > -1, gains >= 0. The sample time is checked with dt.
  std::optional<FieldProblem> validate() const;
};

/// "the error is a fraction, not a percentage: 20 % would be 0.2": the hint for
/// a delay_error that reads as a percentage (20 for 20 %).
std::string delay_error_percentage_hint(double delay_error);

/// Everything a controller may be designed on, owned by the closed loop that
/// builds it; a controller may keep references to these for its lifetime.
struct ControllerSetup {
  const Vehicle& vehicle;            ///< the plant's vehicle model
  const ActuatorParams& actuator;    ///< bandwidths and limits of both channels
  const ManeuverParams& maneuver;    ///< the known reference manoeuvre
  const ControllerParams& params;    ///< scenario section [controller]
  double sample_time;                ///< s, the one sample time of the loop
  Measurement initial;               ///< the measurement for t <= 0 (the past before the run)
};

}  // namespace supercav
