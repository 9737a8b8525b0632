#pragma once
/// The paper's switched feedback-linearising tracking controller
/// (docs/model.md section 5; paper eqs. 8-15 and 31-38).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"
#include "supercav/lanes.hpp"

#include <stdexcept>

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
///
/// The law and its memory for T = double (one run) or Batch (one run per lane;
/// the lanes share the setup except the nominal gap).
template <class T>
class FeedbackLinearizingLaw {
 public:
  /// `nominal_gap` (m) per lane; the setup's vehicle gives it for one run.
  /// Throws std::invalid_argument when the decoupling matrix b is singular.
  FeedbackLinearizingLaw(const ControllerSetup& setup, const T& nominal_gap);

  /// Stores the measurement x taken at t, then inverts the model for the
  /// accelerations that track `reference`, the manoeuvre at t.
  Vec2<T> compute(double t, const Vec4<T>& x, const ReferencePoint& reference);
  /// Empties the measurement memory.
  void reset() { memory_.clear(); }

  /// The assumed delay tau_hat, s.
  double assumed_delay() const { return assumed_delay_; }

 private:
  const Vehicle& vehicle_;
  bool planing_compensation_;
  TrackingGains gains_;
  double assumed_delay_;
  T nominal_gap_;
  Matrix2 b_inverse_;
  BasicStateHistory<T> memory_;
};

// Compiled once in feedback_linearizing_controller.cpp; the definitions below
// serve the batch engine's wider instruction sets (batch_simulator.hpp).
extern template class FeedbackLinearizingLaw<double>;
#ifndef SUPERCAV_LANE_KERNEL_FILE
extern template class FeedbackLinearizingLaw<Batch>;
#endif

template <class T>
FeedbackLinearizingLaw<T>::FeedbackLinearizingLaw(const ControllerSetup& setup, const T& nominal_gap)
    : vehicle_(setup.vehicle),
      planing_compensation_(setup.params.planing_compensation),
      gains_(setup.params.gains),
      assumed_delay_(setup.vehicle.delay * (1.0 + setup.params.delay_error)),
      nominal_gap_(nominal_gap),
      memory_(setup.sample_time, assumed_delay_, setup.initial.x.cast<T>()) {
  if (!has_invertible_decoupling(vehicle_.linear)) {
    throw std::invalid_argument("the decoupling matrix M^-1 B_wq is singular: the inversion controller is undefined");
  }
  b_inverse_ = decoupling_inverse(vehicle_.linear);
}

template <class T>
Vec2<T> FeedbackLinearizingLaw<T>::compute(double t, const Vec4<T>& x, const ReferencePoint& reference) {
  memory_.push(x);
  const LinearModel& lm = vehicle_.linear;
  T planing_estimate(0.0);
  if (planing_compensation_) {
    const Vec4<T> remembered = memory_.linear(t - assumed_delay_);
    planing_estimate = planing_contact<T>(vehicle_.params, x, remembered, nominal_gap_).force;
  }
  const TrackingGains& k = gains_;
  const T &w = x[2], &q = x[3];
  const T z_rate = w - lm.V * x[1];
  const T v1 = -k.k110 * (x[0] - reference.z) - k.k111 * (z_rate - reference.z_dot);
  const T v2 = -k.k220 * (x[1] - reference.theta) - k.k221 * (q - reference.q);
  const T demand_z =
      reference.z_ddot + v1 - lm.a(0, 0) * w - (lm.a(0, 1) - lm.V) * q - lm.gv[0] - lm.pv[0] * planing_estimate;
  const T demand_theta =
      reference.q_dot + v2 - lm.a(1, 0) * w - lm.a(1, 1) * q - lm.gv[1] - lm.pv[1] * planing_estimate;
  // b^-1 * demand, in Eigen's order.
  const Matrix2& b = b_inverse_;
  return Vec2<T>(b(0, 0) * demand_z + b(0, 1) * demand_theta, b(1, 0) * demand_z + b(1, 1) * demand_theta);
}


/// The law for one run behind the Controller interface (controller.type = "feedback_linearizing").
class FeedbackLinearizingController final : public Controller {
 public:
  /// Throws std::invalid_argument when the decoupling matrix b is singular.
  explicit FeedbackLinearizingController(const ControllerSetup& setup)
      : law_(setup, setup.vehicle.cavity.nominal_gap) {}

  Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) override {
    return law_.compute(t, measured.x, reference);
  }
  void reset() override { law_.reset(); }

  /// The controller's assumed delay tau_hat, s.
  double assumed_delay() const { return law_.assumed_delay(); }

 private:
  FeedbackLinearizingLaw<double> law_;
};

}  // namespace supercav
