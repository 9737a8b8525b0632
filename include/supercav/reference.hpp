#pragma once
/// Obstacle-avoidance reference manoeuvre (docs/model.md section 7; paper section V).

#include "supercav/field_problem.hpp"

namespace supercav {

/// Rise by `amplitude`, hold, return; times in s, amplitude in m (up is positive).
struct ManeuverParams {
  double amplitude = 17.5;      ///< A, m
  double start = 0.2;           ///< t1, s: the rise begins
  double rise = 1.6;            ///< Tr, s: duration of the rise and of the return
  double hold = 0.4;            ///< s between the end of the rise and the return
  double pitch_alignment = 1.0; ///< kappa: 1 points the body along the path

  /// The first setting out of range ("maneuver.*"): rise > 0, start and hold >= 0.
  std::optional<FieldProblem> validate() const;
};

/// A value of the smooth step and its first three derivatives with respect to u.
struct SmoothStep {
  double value, d1, d2, d3;
};

/// C^3 smooth step s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 on [0, 1]: 0 below, 1 above,
/// with zero slope, curvature and jerk at both ends.
[[gnu::always_inline]] inline SmoothStep smooth_step(double u) {
  if (u <= 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (u >= 1.0) return {1.0, 0.0, 0.0, 0.0};
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
  return {u4 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3),
          u3 * (140.0 - 420.0 * u + 420.0 * u2 - 140.0 * u3),
          u2 * (420.0 - 1680.0 * u + 2100.0 * u2 - 840.0 * u3),
          u * (840.0 - 5040.0 * u + 8400.0 * u2 - 4200.0 * u3)};
}

/// Reference depth, pitch and their derivatives at one instant.
struct ReferencePoint {
  double z, z_dot, z_ddot, z_dddot;  ///< m, m/s, m/s^2, m/s^3
  double theta, q, q_dot;            ///< rad, rad/s, rad/s^2

  bool operator==(const ReferencePoint&) const = default;
};

/// The reference's depth and pitch alone: what the record and the divergence
/// rule compare the state with.
struct ReferencePose {
  double z;      ///< m
  double theta;  ///< rad
};

/// The manoeuvre flown at one speed, with its per-run constants worked out once
/// (the simulator and the controller ask for it at every step):
/// z_ref(t) = -A s((t - t1)/Tr) before the return start t3 = t1 + Tr + hold,
/// -A (1 - s((t - t3)/Tr)) after; theta_ref = -kappa z_ref'/V and its derivatives.
class ReferenceTrack {
 public:
  /// `speed` V in m/s.
  ReferenceTrack(const ManeuverParams& maneuver, double speed);
  /// The reference at time t, s.
  [[gnu::always_inline]] ReferencePoint at(double t) const;
  /// Its depth and pitch; inline, so that only they are computed.
  [[gnu::always_inline]] ReferencePose pose_at(double t) const {
    const ReferencePoint r = at(t);
    return {r.z, r.theta};
  }

 private:
  double amplitude_;             // A, m
  double start_;                 // t1, s
  double return_start_;          // t3, s
  double per_rise_;              // 1/Tr, 1/s
  double pitch_per_climb_rate_;  // -kappa/V, s/m
};

inline ReferencePoint ReferenceTrack::at(double t) const {
  const double A = amplitude_;
  const bool rising = t < return_start_;
  const SmoothStep s = smooth_step((t - (rising ? start_ : return_start_)) * per_rise_);
  // Rising: z = -A s; returning: z = -A (1 - s), so the derivatives change sign.
  const double scale = (rising ? -A : A) * per_rise_;
  ReferencePoint r{};
  // Adding +0.0 keeps -0 (from -A * 0) out of the output files.
  r.z = (rising ? -A * s.value : -A * (1.0 - s.value)) + 0.0;
  r.z_dot = scale * s.d1;
  r.z_ddot = scale * per_rise_ * s.d2;
  r.z_dddot = scale * per_rise_ * per_rise_ * s.d3;
  const double k = pitch_per_climb_rate_;
  r.theta = k * r.z_dot;
  r.q = k * r.z_ddot;
  r.q_dot = k * r.z_dddot;
  return r;
}

/// ReferenceTrack(maneuver, speed).at(t).
ReferencePoint reference_at(const ManeuverParams& maneuver, double speed, double t);

}  // namespace supercav
