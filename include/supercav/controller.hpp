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
  /// Commanded deflections [delta_f, delta_c] (rad) for the measurement taken at t.
  /// Throws ControllerFailure when it cannot give a command.
  virtual Deflection compute(double t, const Measurement& measured) = 0;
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

/// Scenario section [controller].
struct ControllerParams {
  std::string type = "feedback_linearizing";  ///< which controller (controller_types())
  double delay_error = 0.0;            ///< the controller assumes tau_hat = tau (1 + delay_error)
  std::optional<double> sample_time;   ///< s, a multiple of dt; unset means dt
  bool planing_compensation = true;    ///< feedback_linearizing: false forces the planing estimate to zero
  TrackingGains gains;                 ///< feedback_linearizing: pole placement

  /// The first setting out of range ("controller.*"): a known type,
  /// delay_error > -1, gains >= 0. The sample time is checked with dt.
  std::optional<FieldProblem> validate() const;
};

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
