#include "supercav/reference.hpp"

#include <gtest/gtest.h>

namespace {

using namespace supercav;

TEST(SmoothStep, EndsAndSymmetry) {
  EXPECT_EQ(smooth_step(-0.5).value, 0.0);
  EXPECT_EQ(smooth_step(1.5).value, 1.0);
  EXPECT_NEAR(smooth_step(1.0 - 1e-12).value, 1.0, 1e-9);
  EXPECT_NEAR(smooth_step(0.5).value, 0.5, 1e-15);
  for (double u : {0.1, 0.3, 0.45}) EXPECT_NEAR(smooth_step(u).value + smooth_step(1.0 - u).value, 1.0, 1e-14);
}

TEST(SmoothStep, DerivativesMatchFiniteDifferences) {
  const double h = 1e-5;
  for (double u : {0.05, 0.2, 0.5, 0.77, 0.95}) {
    const SmoothStep s = smooth_step(u), up = smooth_step(u + h), dn = smooth_step(u - h);
    EXPECT_NEAR(s.d1, (up.value - dn.value) / (2 * h), 1e-7);
    EXPECT_NEAR(s.d2, (up.d1 - dn.d1) / (2 * h), 1e-6);
    EXPECT_NEAR(s.d3, (up.d2 - dn.d2) / (2 * h), 1e-5);
  }
}

TEST(SmoothStep, IsThreeTimesContinuouslyDifferentiableAtTheEnds) {
  for (double u : {1e-7, 1.0 - 1e-7}) {
    const SmoothStep s = smooth_step(u);
    EXPECT_NEAR(s.d1, 0.0, 1e-12);
    EXPECT_NEAR(s.d2, 0.0, 1e-9);
    EXPECT_NEAR(s.d3, 0.0, 1e-4);
  }
}

TEST(Reference, RisesHoldsAndReturns) {
  const ManeuverParams m;  // 17.5 m, start 0.2, rise 1.6, hold 0.4
  EXPECT_EQ(reference_at(m, 75.0, 0.1).z, 0.0);
  EXPECT_NEAR(reference_at(m, 75.0, 1.0).z, -8.75, 1e-12);
  EXPECT_NEAR(reference_at(m, 75.0, 2.0).z, -17.5, 1e-12);
  EXPECT_NEAR(reference_at(m, 75.0, 2.2).z, -17.5, 1e-12);
  EXPECT_NEAR(reference_at(m, 75.0, 3.0).z, -8.75, 1e-12);
  EXPECT_EQ(reference_at(m, 75.0, 3.9).z, 0.0);
}

TEST(Reference, DerivativesAreConsistentAcrossTheWholeManeuver) {
  ManeuverParams m;
  m.pitch_alignment = 0.9;
  const double h = 1e-6;
  for (double t = 0.25; t < 4.0; t += 0.37) {
    const ReferencePoint r = reference_at(m, 75.0, t);
    const ReferencePoint up = reference_at(m, 75.0, t + h), dn = reference_at(m, 75.0, t - h);
    EXPECT_NEAR(r.z_dot, (up.z - dn.z) / (2 * h), 1e-5) << t;
    EXPECT_NEAR(r.z_ddot, (up.z_dot - dn.z_dot) / (2 * h), 1e-4) << t;
    EXPECT_NEAR(r.z_dddot, (up.z_ddot - dn.z_ddot) / (2 * h), 1e-3) << t;
    EXPECT_NEAR(r.theta, -0.9 * r.z_dot / 75.0, 1e-15);
    EXPECT_NEAR(r.q, (up.theta - dn.theta) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(r.q_dot, (up.q - dn.q) / (2 * h), 1e-5) << t;
  }
}

TEST(Reference, NoseUpWhileClimbing) {
  const ReferencePoint r = reference_at(ManeuverParams{}, 75.0, 1.0);
  EXPECT_LT(r.z_dot, 0.0);
  EXPECT_GT(r.theta, 0.0);
}

}  // namespace
