#pragma once
/// Controllers and the paper's switched feedback-linearising tracking controller
/// (docs/model.md section 5; paper eqs. 8-15 and 31-38).

#include "supercav/history.hpp"
#include "supercav/planing.hpp"
#include "supercav/reference.hpp"
#include "supercav/vehicle.hpp"

#include <optional>

namespace supercav {

/// A sampled controller. The simulator calls `compute` at t = 0, Ts, 2 Ts, ...
/// with the measured plant state and holds the command until the next call.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Commanded deflections [delta_f, delta_c] (rad) for the state `x` measured at t.
  virtual Deflection compute(double t, const PlantState& x) = 0;
  /// Forgets everything from a previous run.
  virtual void reset() = 0;
};

/// Pole-placement gains of the tracking loop (paper eq. 34): closed-loop
/// characteristic polynomials s^2 + k111 s + k110 (depth) and s^2 + k221 s + k220 (pitch).
struct TrackingGains {
  double k110 = 40000.0;  ///< 1/s^2
  double k111 = 400.0;    ///< 1/s
  double k220 = 90000.0;  ///< 1/s^2
  double k221 = 600.0;    ///< 1/s
};

/// Settings of the paper's controller (scenario section [controller]).
struct ControllerParams {
  double delay_error = 0.0;            ///< the controller assumes tau_hat = tau (1 + delay_error)
  std::optional<double> sample_time;   ///< s, a multiple of dt; unset means dt
  bool planing_compensation = true;    ///< false forces the planing estimate to zero
  TrackingGains gains;
};

/// Dynamic inversion of z'' and theta'' with pole placement on the tracking error:
///
///   u = b^-1 [z''_ref + v1 - a11 w - (a12 - V) q - gv1 - pv1 F_hat,
///             theta''_ref + v2 - a21 w - a22 q - gv2 - pv2 F_hat],
///   v1 = -k110 (z - z_ref) - k111 (z' - z'_ref),  v2 = -k220 (theta - theta_ref) - k221 (q - q_ref).
///
/// F_hat is the planing force evaluated on the controller's own memory of its
/// measurements at t - tau_hat (linear interpolation) with the nominal gap, since
/// the wall noise is invisible to it. It ignores the actuator lag.
class FeedbackLinearizingController final : public Controller {
 public:
  /// Throws std::invalid_argument when the decoupling matrix b is singular.
  FeedbackLinearizingController(const Vehicle& vehicle, const ControllerParams& params,
                                const ManeuverParams& maneuver, double sample_time,
                                const PlantState& initial_state);

  /// Stores the measurement, then inverts the model for the demanded accelerations.
  Deflection compute(double t, const PlantState& x) override;
  /// Empties the measurement memory.
  void reset() override { memory_.clear(); }

  /// The controller's assumed delay tau_hat, s.
  double assumed_delay() const { return assumed_delay_; }

 private:
  Vehicle vehicle_;
  ControllerParams params_;
  ManeuverParams maneuver_;
  double assumed_delay_;
  Matrix2 b_inverse_;
  StateHistory memory_;
};

}  // namespace supercav
