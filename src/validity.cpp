#include "supercav/validity.hpp"

#include <fmt/format.h>

#include <cmath>

namespace supercav {

std::optional<FieldProblem> ValidityEnvelope::validate() const {
  if (max_immersion) {
    if (auto problem = first_not_positive({{"validity.max_immersion", *max_immersion}})) return problem;
  }
  return first_not_positive({{"validity.max_pitch", max_pitch},
                             {"validity.max_planing_angle", max_planing_angle},
                             {"validity.max_angle_of_attack", max_angle_of_attack}});
}

std::optional<ValidityViolation> validity_violation(const ValidityEnvelope& envelope, const VehicleParams& vehicle,
                                                    const PlantState& x, const Deflection& delta,
                                                    const PlaningContact& contact) {
  using Check = ValidityViolation::Check;
  const double fin = (x[2] + vehicle.L * x[3]) / vehicle.V + delta[0];
  const double cavitator = x[2] / vehicle.V + delta[1];
  const std::pair<Check, double> values[] = {{Check::planing_angle, contact.angle},
                                             {Check::pitch, x[1]},
                                             {Check::fin_angle_of_attack, fin},
                                             {Check::cavitator_angle_of_attack, cavitator}};
  const double max_immersion = envelope.max_immersion.value_or(vehicle.R);
  if (contact.immersion > max_immersion) return ValidityViolation{Check::immersion, contact.immersion, max_immersion};
  for (const auto& [check, value] : values) {
    const double limit = check == Check::planing_angle ? envelope.max_planing_angle
                         : check == Check::pitch       ? envelope.max_pitch
                                                       : envelope.max_angle_of_attack;
    if (std::abs(value) > limit) return ValidityViolation{check, value, limit};
  }
  return std::nullopt;
}

std::string describe(const ValidityViolation& v, const ValidityEnvelope& envelope) {
  using Check = ValidityViolation::Check;
  switch (v.check) {
    case Check::immersion:
      return fmt::format("immersion {:.4g} m exceeds {} = {:.4g} m", v.value,
                         envelope.max_immersion ? "validity.max_immersion" : "R", v.limit);
    case Check::planing_angle:
      return fmt::format("planing angle {:.4g} rad exceeds validity.max_planing_angle = {:g} rad", v.value, v.limit);
    case Check::pitch:
      return fmt::format("pitch {:.4g} rad exceeds validity.max_pitch = {:g} rad", v.value, v.limit);
    case Check::fin_angle_of_attack:
      return fmt::format("fin angle of attack {:.4g} rad exceeds validity.max_angle_of_attack = {:g} rad", v.value,
                         v.limit);
    case Check::cavitator_angle_of_attack:
      return fmt::format("cavitator angle of attack {:.4g} rad exceeds validity.max_angle_of_attack = {:g} rad",
                         v.value, v.limit);
  }
  return {};
}

}  // namespace supercav
