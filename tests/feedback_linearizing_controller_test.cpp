#include "supercav/feedback_linearizing_controller.hpp"

#include "supercav/dynamics.hpp"

#include <gtest/gtest.h>

namespace {

using namespace supercav;

// z'' and theta'' of the plant for state x, delayed state xd and deflection u.
Vector2 accelerations(const Vehicle& v, const PlantState& x, const PlantState& xd, const Deflection& u) {
  const PlantState rate = plant_derivative(v, x, xd, u, v.cavity.nominal_gap);
  return Vector2(rate[2] - v.params.V * rate[1], rate[3]);
}

struct Case {
  Vehicle vehicle = make_vehicle(VehicleParams{});
  ActuatorParams actuator;
  ManeuverParams maneuver;
  double sample_time = 1e-3;
  // Nose up enough that the transom presses on the lower wall: e = L theta > gap.
  PlantState x = PlantState(-0.2, 0.03, 0.5, 0.1);

  // The controller for `params` whose past before t = 0 is `initial`.
  FeedbackLinearizingController controller(const ControllerParams& params, const PlantState& initial) const {
    return FeedbackLinearizingController(
        ControllerSetup{vehicle, actuator, maneuver, params, sample_time, Measurement{initial, Deflection::Zero()}});
  }
  // The manoeuvre at t, as the simulator hands it to the controller.
  ReferencePoint reference(double t) const { return reference_at(maneuver, vehicle.linear.V, t); }
};

Measurement measurement(const PlantState& x) { return Measurement{x, Deflection::Zero()}; }

// Feeds the same measurement for 0.1 s, so the memory at t - tau_hat equals x.
Deflection steady_command(FeedbackLinearizingController& c, const Case& k, double& t) {
  Deflection u;
  for (int i = 0; i <= 100; ++i) {
    t = i * k.sample_time;
    u = c.compute(t, measurement(k.x), k.reference(t));
  }
  return u;
}

TEST(FeedbackLinearization, CommandedAccelerationsAreTheLinearTargetsWhilePlaning) {
  Case k;
  FeedbackLinearizingController c = k.controller(ControllerParams{}, k.x);
  double t = 0;
  const Deflection u = steady_command(c, k, t);
  ASSERT_EQ(planing_contact(k.vehicle.params, k.x, k.x, k.vehicle.cavity.nominal_gap).mode,
            PlaningMode::bottom_planing);

  const ReferencePoint r = reference_at(k.maneuver, 75.0, t);
  const TrackingGains g;
  const double z_rate = k.x[2] - 75.0 * k.x[1];
  const double v1 = -g.k110 * (k.x[0] - r.z) - g.k111 * (z_rate - r.z_dot);
  const double v2 = -g.k220 * (k.x[1] - r.theta) - g.k221 * (k.x[3] - r.q);
  const Vector2 acc = accelerations(k.vehicle, k.x, k.x, u);
  EXPECT_NEAR(acc[0], r.z_ddot + v1, 1e-6 * std::abs(v1));
  EXPECT_NEAR(acc[1], r.q_dot + v2, 1e-6 * std::abs(v2));
}

TEST(FeedbackLinearization, WithoutCompensationThePlaningForceIsLeftOver) {
  Case k;
  ControllerParams params;
  params.planing_compensation = false;
  FeedbackLinearizingController compensated = k.controller(ControllerParams{}, k.x);
  FeedbackLinearizingController plain = k.controller(params, k.x);
  double t = 0;
  const Deflection u_comp = steady_command(compensated, k, t);
  const Deflection u_plain = steady_command(plain, k, t);
  const double force = planing_contact(k.vehicle.params, k.x, k.x, k.vehicle.cavity.nominal_gap).force;
  ASSERT_NE(force, 0.0);
  // b (u_comp - u_plain) = -pv F_p
  const Vector2 diff = k.vehicle.linear.b * (u_comp - u_plain);
  EXPECT_NEAR(diff[0], -k.vehicle.linear.pv[0] * force, 1e-9 * std::abs(force));
  EXPECT_NEAR(diff[1], -k.vehicle.linear.pv[1] * force, 1e-9 * std::abs(force));
}

TEST(FeedbackLinearization, AssumedDelayCarriesTheDelayError) {
  Case k;
  ControllerParams params;
  params.delay_error = 0.25;
  FeedbackLinearizingController c = k.controller(params, k.x);
  EXPECT_DOUBLE_EQ(c.assumed_delay(), 0.024 * 1.25);
}

TEST(FeedbackLinearization, PlaningEstimateReadsTheMemoryAtTheAssumedDelay) {
  // Measurements whose depth ramps in time (linear interpolation of them is
  // exact): the two controllers differ only in the remembered state they feed
  // the planing formula, x(t - tau) against x(t - 1.5 tau).
  Case k;
  ControllerParams late;
  late.delay_error = 0.5;
  FeedbackLinearizingController exact = k.controller(ControllerParams{}, PlantState::Zero());
  FeedbackLinearizingController delayed = k.controller(late, PlantState::Zero());
  const auto measured = [&](double t) {
    PlantState x = k.x;
    x[0] += 2.0 * t;
    return x;
  };
  Deflection a, b;
  double t = 0;
  for (int i = 0; i <= 100; ++i) {
    t = i * k.sample_time;
    a = exact.compute(t, measurement(measured(t)), k.reference(t));
    b = delayed.compute(t, measurement(measured(t)), k.reference(t));
  }
  const double tau = k.vehicle.delay, gap = k.vehicle.cavity.nominal_gap;
  const double f_exact = planing_contact(k.vehicle.params, measured(t), measured(t - tau), gap).force;
  const double f_late = planing_contact(k.vehicle.params, measured(t), measured(t - 1.5 * tau), gap).force;
  ASSERT_GT(std::abs(f_exact - f_late), 1e-4 * std::abs(f_exact));
  // b (u_exact - u_late) = -pv (F_exact - F_late)
  const Vector2 diff = k.vehicle.linear.b * (a - b);
  EXPECT_NEAR(diff[0], -k.vehicle.linear.pv[0] * (f_exact - f_late), 1e-9 * std::abs(f_exact));
  EXPECT_NEAR(diff[1], -k.vehicle.linear.pv[1] * (f_exact - f_late), 1e-9 * std::abs(f_exact));
}

TEST(FeedbackLinearization, SingularDecouplingMatrixIsRefused) {
  VehicleParams p;
  p.n = 0.0;  // no fin: z'' and theta'' cannot be commanded independently
  Case k;
  k.vehicle = make_vehicle(p);
  EXPECT_THROW(k.controller(ControllerParams{}, PlantState::Zero()), std::invalid_argument);
}

}  // namespace
