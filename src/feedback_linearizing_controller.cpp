#include "supercav/feedback_linearizing_controller.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace supercav {

template <class T>
FeedbackLinearizingLaw<T>::FeedbackLinearizingLaw(const ControllerSetup& setup, const T& nominal_gap)
    : vehicle_(setup.vehicle),
      reference_(setup.maneuver, setup.vehicle.linear.V),
      planing_compensation_(setup.params.planing_compensation),
      gains_(setup.params.gains),
      assumed_delay_(setup.vehicle.delay * (1.0 + setup.params.delay_error)),
      nominal_gap_(nominal_gap),
      memory_(setup.sample_time, assumed_delay_, setup.initial.x.cast<T>()) {
  if (!has_invertible_decoupling(vehicle_.linear)) {
    throw std::invalid_argument("the decoupling matrix M^-1 B_wq is singular: the inversion controller is undefined");
  }
  b_inverse_ = vehicle_.linear.b.inverse();
}

template <class T>
Vec2<T> FeedbackLinearizingLaw<T>::compute(double t, const Vec4<T>& x) {
  memory_.push(x);
  const LinearModel& lm = vehicle_.linear;
  T planing_estimate(0.0);
  if (planing_compensation_) {
    const Vec4<T> remembered = memory_.linear(t - assumed_delay_);
    planing_estimate = planing_contact<T>(vehicle_.params, x, remembered, nominal_gap_).force;
  }
  const ReferencePoint ref = reference_.at(t);
  const TrackingGains& k = gains_;
  const T &w = x[2], &q = x[3];
  const T z_rate = w - lm.V * x[1];
  const T v1 = -k.k110 * (x[0] - ref.z) - k.k111 * (z_rate - ref.z_dot);
  const T v2 = -k.k220 * (x[1] - ref.theta) - k.k221 * (q - ref.q);
  const T demand_z =
      ref.z_ddot + v1 - lm.a(0, 0) * w - (lm.a(0, 1) - lm.V) * q - lm.gv[0] - lm.pv[0] * planing_estimate;
  const T demand_theta = ref.q_dot + v2 - lm.a(1, 0) * w - lm.a(1, 1) * q - lm.gv[1] - lm.pv[1] * planing_estimate;
  // b^-1 * demand, in Eigen's order.
  const Matrix2& b = b_inverse_;
  return Vec2<T>(b(0, 0) * demand_z + b(0, 1) * demand_theta, b(1, 0) * demand_z + b(1, 1) * demand_theta);
}

template class FeedbackLinearizingLaw<double>;
template class FeedbackLinearizingLaw<Batch>;

}  // namespace supercav
