#pragma once
/// The paper's switched feedback-linearising tracking controller
/// (docs/model.md section 5; paper eqs. 8-15 and 31-38).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"
#include "supercav/lanes.hpp"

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

  /// Stores the measurement x taken at t, then inverts the model for the demanded accelerations.
  Vec2<T> compute(double t, const Vec4<T>& x);
  /// Empties the measurement memory.
  void reset() { memory_.clear(); }

  /// The assumed delay tau_hat, s.
  double assumed_delay() const { return assumed_delay_; }

 private:
  const Vehicle& vehicle_;
  ReferenceTrack reference_;
  bool planing_compensation_;
  TrackingGains gains_;
  double assumed_delay_;
  T nominal_gap_;
  Matrix2 b_inverse_;
  BasicStateHistory<T> memory_;
};

extern template class FeedbackLinearizingLaw<double>;
extern template class FeedbackLinearizingLaw<Batch>;

/// The law for one run behind the Controller interface (controller.type = "feedback_linearizing").
class FeedbackLinearizingController final : public Controller {
 public:
  /// Throws std::invalid_argument when the decoupling matrix b is singular.
  explicit FeedbackLinearizingController(const ControllerSetup& setup)
      : law_(setup, setup.vehicle.cavity.nominal_gap) {}

  Deflection compute(double t, const Measurement& measured) override { return law_.compute(t, measured.x); }
  void reset() override { law_.reset(); }

  /// The controller's assumed delay tau_hat, s.
  double assumed_delay() const { return law_.assumed_delay(); }

 private:
  FeedbackLinearizingLaw<double> law_;
};

}  // namespace supercav
