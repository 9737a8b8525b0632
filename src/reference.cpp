#include "supercav/reference.hpp"

namespace supercav {

std::optional<FieldProblem> ManeuverParams::validate() const {
  if (auto problem = first_not_positive({{"maneuver.rise", rise}})) return problem;
  return first_negative({{"maneuver.start", start}, {"maneuver.hold", hold}});
}

SmoothStep smooth_step(double u) {
  if (u <= 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (u >= 1.0) return {1.0, 0.0, 0.0, 0.0};
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
  return {u4 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3),
          u3 * (140.0 - 420.0 * u + 420.0 * u2 - 140.0 * u3),
          u2 * (420.0 - 1680.0 * u + 2100.0 * u2 - 840.0 * u3),
          u * (840.0 - 5040.0 * u + 8400.0 * u2 - 4200.0 * u3)};
}

ReferenceTrack::ReferenceTrack(const ManeuverParams& maneuver, double speed)
    : amplitude_(maneuver.amplitude),
      start_(maneuver.start),
      return_start_(maneuver.start + maneuver.rise + maneuver.hold),
      per_rise_(1.0 / maneuver.rise),
      pitch_per_climb_rate_(-maneuver.pitch_alignment / speed) {}

ReferencePoint ReferenceTrack::at(double t) const {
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

ReferencePoint reference_at(const ManeuverParams& maneuver, double speed, double t) {
  return ReferenceTrack(maneuver, speed).at(t);
}

}  // namespace supercav
