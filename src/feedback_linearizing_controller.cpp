#include "supercav/feedback_linearizing_controller.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace supercav {

FeedbackLinearizingController::FeedbackLinearizingController(const ControllerSetup& setup)
    : vehicle_(setup.vehicle),
      maneuver_(setup.maneuver),
      planing_compensation_(setup.params.planing_compensation),
      gains_(setup.params.gains),
      assumed_delay_(setup.vehicle.delay * (1.0 + setup.params.delay_error)),
      memory_(setup.sample_time, assumed_delay_, setup.initial.x) {
  if (!has_invertible_decoupling(vehicle_.linear)) {
    throw std::invalid_argument("the decoupling matrix M^-1 B_wq is singular: the inversion controller is undefined");
  }
  b_inverse_ = vehicle_.linear.b.inverse();
}

Deflection FeedbackLinearizingController::compute(double t, const Measurement& measured) {
  const PlantState& x = measured.x;
  memory_.push(x);
  const LinearModel& lm = vehicle_.linear;
  double planing_estimate = 0.0;
  if (planing_compensation_) {
    const PlantState remembered = memory_.linear(t - assumed_delay_);
    planing_estimate = planing_contact(vehicle_.params, x, remembered, vehicle_.cavity.nominal_gap).force;
  }
  const ReferencePoint ref = reference_at(maneuver_, lm.V, t);
  const TrackingGains& k = gains_;
  const double w = x[2], q = x[3];
  const double z_rate = w - lm.V * x[1];
  const double v1 = -k.k110 * (x[0] - ref.z) - k.k111 * (z_rate - ref.z_dot);
  const double v2 = -k.k220 * (x[1] - ref.theta) - k.k221 * (q - ref.q);
  const Vector2 demand(
      ref.z_ddot + v1 - lm.a(0, 0) * w - (lm.a(0, 1) - lm.V) * q - lm.gv[0] - lm.pv[0] * planing_estimate,
      ref.q_dot + v2 - lm.a(1, 0) * w - lm.a(1, 1) * q - lm.gv[1] - lm.pv[1] * planing_estimate);
  return b_inverse_ * demand;
}

}  // namespace supercav
