#pragma once
/// The paper's switched feedback-linearising tracking controller
/// (docs/model.md section 5; paper eqs. 8-15 and 31-38).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"

namespace supercav {

/// Dynamic inversion of z'' and theta'' with pole placement on the tracking error:
///
///   u = b^-1 [z''_ref + v1 - a11 w - (a12 - V) q - gv1 - pv1 F_hat,
///             theta''_ref + v2 - a21 w - a22 q - gv2 - pv2 F_hat],
///   v1 = -k110 (z - z_ref) - k111 (z' - z'_ref),  v2 = -k220 (theta - theta_ref) - k221 (q - q_ref).
///
/// F_hat is the planing force evaluated on the controller's own memory of its
/// measurements at t - tau_hat (linear interpolation) with the nominal gap, since
/// the wall noise is invisible to it. It ignores the actuator lag, the actuator
/// positions and the limits.
class FeedbackLinearizingController final : public Controller {
 public:
  /// Throws std::invalid_argument when the decoupling matrix b is singular.
  explicit FeedbackLinearizingController(const ControllerSetup& setup);

  /// Stores the measurement, then inverts the model for the demanded accelerations.
  Deflection compute(double t, const Measurement& measured) override;
  /// Empties the measurement memory.
  void reset() override { memory_.clear(); }

  /// The controller's assumed delay tau_hat, s.
  double assumed_delay() const { return assumed_delay_; }

 private:
  const Vehicle& vehicle_;
  const ManeuverParams& maneuver_;
  bool planing_compensation_;
  TrackingGains gains_;
  double assumed_delay_;
  Matrix2 b_inverse_;
  StateHistory memory_;
};

}  // namespace supercav
