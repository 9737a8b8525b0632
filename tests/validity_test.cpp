#include "supercav/validity.hpp"

#include <gtest/gtest.h>


namespace {

using namespace supercav;

PlaningContact contact(double immersion, double angle) {
  PlaningContact c;
  c.mode = PlaningMode::bottom_planing;
  c.immersion = immersion;
  c.angle = angle;
  return c;
}

const VehicleParams vehicle;  // R = 0.0508 m, L = 1.8 m, V = 75 m/s

ValidityEnvelope strict() {
  ValidityEnvelope envelope;
  envelope.max_angle_of_attack = 0.4;
  return envelope;
}

std::string violation(const PlantState& x, const Deflection& delta, const PlaningContact& c,
                      const ValidityEnvelope& envelope = {}) {
  const auto v = validity_violation(envelope, vehicle, x, delta, c);
  return v ? describe(*v, envelope) : std::string();
}

TEST(Validity, InsideTheEnvelopeNothingIsSaid) {
  EXPECT_EQ(violation(PlantState(1.0, 0.3, 2.0, 0.5), Deflection(0.3, 0.2), contact(0.05, 0.3)), "");
}

TEST(Validity, EachCheckNamesItsLimit) {
  const PlantState level = PlantState::Zero();
  EXPECT_EQ(violation(level, Deflection::Zero(), contact(0.0612, 0.0)), "immersion 0.0612 m exceeds R = 0.0508 m");
  ValidityEnvelope deeper;
  deeper.max_immersion = 0.07;
  EXPECT_EQ(violation(level, Deflection::Zero(), contact(0.0612, 0.0), deeper), "");
  EXPECT_EQ(violation(level, Deflection::Zero(), contact(0.01, -0.45)),
            "planing angle -0.45 rad exceeds validity.max_planing_angle = 0.4 rad");
  EXPECT_EQ(violation(PlantState(0, 0.41, 0, 0), Deflection::Zero(), PlaningContact{}),
            "pitch 0.41 rad exceeds validity.max_pitch = 0.4 rad");
  // Fin: (w + L q)/V + delta_f = (3 + 1.8 * 10)/75 + 0.2 = 0.48.
  EXPECT_EQ(violation(PlantState(0, 0, 3.0, 10.0), Deflection(0.2, 0.0), PlaningContact{}), "");
  EXPECT_EQ(violation(PlantState(0, 0, 3.0, 10.0), Deflection(0.2, 0.0), PlaningContact{}, strict()),
            "fin angle of attack 0.48 rad exceeds validity.max_angle_of_attack = 0.4 rad");
  // Cavitator: w/V + delta_c = 7.5/75 + 0.35 = 0.45 (the fin sees 0.1 - 0.2 = -0.1).
  EXPECT_EQ(violation(PlantState(0, 0, 7.5, 0), Deflection(-0.2, 0.35), PlaningContact{}, strict()),
            "cavitator angle of attack 0.45 rad exceeds validity.max_angle_of_attack = 0.4 rad");
}

TEST(Validity, AValueJustBeyondItsLimitReadsDifferentlyFromIt) {
  EXPECT_EQ(violation(PlantState(0, 0.400012, 0, 0), Deflection::Zero(), PlaningContact{}),
            "pitch 0.40001 rad exceeds validity.max_pitch = 0.4 rad");
  EXPECT_EQ(violation(PlantState::Zero(), Deflection::Zero(), contact(0.01, -0.4003)),
            "planing angle -0.4003 rad exceeds validity.max_planing_angle = 0.4 rad");
  // The limit gets the value's digits too: not "0.0123451 m exceeds ... = 0.01235 m".
  ValidityEnvelope fine;
  fine.max_immersion = 0.012345;
  EXPECT_EQ(violation(PlantState::Zero(), Deflection::Zero(), contact(0.0123451, 0.0), fine),
            "immersion 0.0123451 m exceeds validity.max_immersion = 0.012345 m");
}

TEST(Validity, LimitsMustBePositive) {
  ValidityEnvelope envelope;
  EXPECT_FALSE(envelope.validate());
  envelope.max_pitch = 0.0;
  EXPECT_EQ(envelope.validate()->key, "validity.max_pitch");
  envelope = ValidityEnvelope{};
  envelope.max_immersion = -1.0;
  EXPECT_EQ(envelope.validate()->key, "validity.max_immersion");
}

}  // namespace
