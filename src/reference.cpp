#include "supercav/reference.hpp"

namespace supercav {

std::optional<FieldProblem> ManeuverParams::validate() const {
  if (auto problem = first_not_positive({{"maneuver.rise", rise}})) return problem;
  return first_negative({{"maneuver.start", start}, {"maneuver.hold", hold}});
}

ReferenceTrack::ReferenceTrack(const ManeuverParams& maneuver, double speed)
    : amplitude_(maneuver.amplitude),
      start_(maneuver.start),
      return_start_(maneuver.start + maneuver.rise + maneuver.hold),
      per_rise_(1.0 / maneuver.rise),
      pitch_per_climb_rate_(-maneuver.pitch_alignment / speed) {}

ReferencePoint reference_at(const ManeuverParams& maneuver, double speed, double t) {
  return ReferenceTrack(maneuver, speed).at(t);
}

}  // namespace supercav
