#include "supercav/controller.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace supercav {

FeedbackLinearizingController::FeedbackLinearizingController(const Vehicle& vehicle,
                                                             const ControllerParams& params,
                                                             const ManeuverParams& maneuver,
                                                             double sample_time,
                                                             const PlantState& initial_state)
    : vehicle_(vehicle),
      params_(params),
      maneuver_(maneuver),
      assumed_delay_(vehicle.delay * (1.0 + params.delay_error)),
      memory_(sample_time, assumed_delay_, initial_state) {
  if (!has_invertible_decoupling(vehicle.linear)) {
    throw std::invalid_argument("the decoupling matrix M^-1 B_wq is singular: the inversion controller is undefined");
  }
  b_inverse_ = vehicle.linear.b.inverse();
}

Deflection FeedbackLinearizingController::compute(double t, const PlantState& x) {
  memory_.push(x);
  const LinearModel& lm = vehicle_.linear;
  double planing_estimate = 0.0;
  if (params_.planing_compensation) {
    const PlantState remembered = memory_.linear(t - assumed_delay_);
    planing_estimate = planing_contact(vehicle_.params, x, remembered, vehicle_.cavity.nominal_gap).force;
  }
  const ReferencePoint ref = reference_at(maneuver_, lm.V, t);
  const TrackingGains& k = params_.gains;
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
