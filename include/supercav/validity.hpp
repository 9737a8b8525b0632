#pragma once
/// The range in which the model's equations hold (docs/model.md, "Validity
/// envelope"). A run that leaves it keeps running; its metrics say when and why.

#include "supercav/field_problem.hpp"
#include "supercav/planing.hpp"
#include "supercav/vehicle.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string>

namespace supercav {

/// Scenario section [validity]. Angles in rad.
struct ValidityEnvelope {
  std::optional<double> max_immersion;  ///< m; unset: the body radius R (the planing formula's geometry)
  double max_pitch = 0.4;               ///< |theta|: small-angle kinematics z' = w - V theta
  double max_planing_angle = 0.4;       ///< |alpha| of a planing contact: the planing force is linear in it
  /// Fins (w + L q)/V + delta_f and cavitator w/V + delta_c: beyond 1 rad the
  /// linear lift errs by more than half; 0.4 holds it to 10 % (docs/model.md).
  double max_angle_of_attack = 1.0;

  /// The first limit that is not > 0 ("validity.*").
  std::optional<FieldProblem> validate() const;
};

/// A failed check: which quantity, its value and the limit it exceeds.
struct ValidityViolation {
  enum class Check { immersion, planing_angle, pitch, fin_angle_of_attack, cavitator_angle_of_attack };
  Check check;
  double value;  ///< m or rad
  double limit;  ///< m or rad
};

/// One quantity the envelope limits (m or rad, per lane for a Batch) and its limit.
template <class T>
struct EnvelopeCheck {
  T value;
  double limit;
};

/// The envelope's checks of the state x with deflections `delta` and wall
/// contact `contact`, in the order of ValidityViolation::Check: the immersion
/// (limited above; R when the envelope sets none), the planing angle, the pitch
/// and the fin's (w + L q)/V + delta_f and cavitator's w/V + delta_c angles of
/// attack (limited in magnitude).
template <class T>
std::array<EnvelopeCheck<T>, 5> envelope_checks(const ValidityEnvelope& envelope, const VehicleParams& vehicle,
                                                const Vec4<T>& x, const Vec2<T>& delta,
                                                const BasicPlaningContact<T>& contact) {
  return {{{contact.immersion, envelope.max_immersion.value_or(vehicle.R)},
           {contact.angle, envelope.max_planing_angle},
           {x[1], envelope.max_pitch},
           {(x[2] + vehicle.L * x[3]) / vehicle.V + delta[0], envelope.max_angle_of_attack},
           {x[2] / vehicle.V + delta[1], envelope.max_angle_of_attack}}};
}

/// Whether the k-th of envelope_checks fails (per lane for a Batch).
template <class T>
auto check_fails(const EnvelopeCheck<T>& check, std::size_t k) {
  return (k == 0 ? check.value : abs_of(check.value)) > T(check.limit);
}

/// Whether any check fails (per lane for a Batch): where validity_violation
/// finds a violation.
template <class T>
auto outside_envelope(const std::array<EnvelopeCheck<T>, 5>& checks) {
  auto outside = check_fails(checks[0], 0);
  for (std::size_t k = 1; k < checks.size(); ++k) outside = outside || check_fails(checks[k], k);
  return outside;
}

/// The first check of `envelope` that the state x with deflections `delta` and
/// wall contact `contact` violates (in the order of ValidityViolation::Check);
/// nullopt inside the envelope. Allocates nothing.
std::optional<ValidityViolation> validity_violation(const ValidityEnvelope& envelope, const VehicleParams& vehicle,
                                                    const PlantState& x, const Deflection& delta,
                                                    const PlaningContact& contact);

/// The violation as a sentence, e.g. "immersion 0.0612 m exceeds R = 0.0508 m".
std::string describe(const ValidityViolation& violation, const ValidityEnvelope& envelope);

}  // namespace supercav
