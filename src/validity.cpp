#include "supercav/validity.hpp"

#include "supercav/number_text.hpp"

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
  static_assert(static_cast<std::size_t>(ValidityViolation::Check::cavitator_angle_of_attack) == 4,
                "envelope_checks lists the checks in their order");
  const auto checks = envelope_checks(envelope, vehicle, x, delta, contact);
  for (std::size_t k = 0; k < checks.size(); ++k) {
    if (check_fails(checks[k], k)) {
      return ValidityViolation{static_cast<ValidityViolation::Check>(k), checks[k].value, checks[k].limit};
    }
  }
  return std::nullopt;
}

std::string describe(const ValidityViolation& v, const ValidityEnvelope& envelope) {
  using Check = ValidityViolation::Check;
  const auto [value, limit] = limit_texts(v.value, v.limit);
  switch (v.check) {
    case Check::immersion:
      return fmt::format("immersion {} m exceeds {} = {} m", value,
                         envelope.max_immersion ? "validity.max_immersion" : "R", limit);
    case Check::planing_angle:
      return fmt::format("planing angle {} rad exceeds validity.max_planing_angle = {} rad", value, limit);
    case Check::pitch:
      return fmt::format("pitch {} rad exceeds validity.max_pitch = {} rad", value, limit);
    case Check::fin_angle_of_attack:
      return fmt::format("fin angle of attack {} rad exceeds validity.max_angle_of_attack = {} rad", value, limit);
    case Check::cavitator_angle_of_attack:
      return fmt::format("cavitator angle of attack {} rad exceeds validity.max_angle_of_attack = {} rad", value,
                         limit);
  }
  return {};
}

}  // namespace supercav
