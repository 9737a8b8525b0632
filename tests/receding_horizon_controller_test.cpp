#include "supercav/receding_horizon_controller.hpp"

#include "supercav/closed_loop.hpp"
#include "supercav/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace {

using namespace supercav;

const Vehicle vehicle = make_vehicle(VehicleParams{});

using Extended = Vector6;

// y' of plant and lags for a held command and a held planing force.
Extended extended_rate(const Extended& y, const Deflection& u, double force, const Vector2& bandwidth) {
  Extended dy;
  dy.head<4>() = plant_derivative<double>(vehicle.linear, y.head<4>(), y.tail<2>(), force);
  dy.tail<2>() = bandwidth.cwiseProduct(u - y.tail<2>());
  return dy;
}

TEST(PredictionModel, MatchesAFineRungeKuttaIntegration) {
  // An independent computation of the same step: RK4 with 1000 substeps.
  const Vector2 bandwidth(200.0, 150.0);
  const double h = 0.003;
  const PredictionModel model = prediction_model(vehicle.linear, bandwidth, h);
  Extended y0;
  y0 << 0.1, 0.02, -0.3, 0.5, 0.08, -0.02;
  const Deflection u(0.2, -0.1);
  const double force = 12.0;
  Extended y = y0;
  const int substeps = 1000;
  const double dt = h / substeps;
  for (int i = 0; i < substeps; ++i) {
    const Extended k1 = extended_rate(y, u, force, bandwidth);
    const Extended k2 = extended_rate(y + 0.5 * dt * k1, u, force, bandwidth);
    const Extended k3 = extended_rate(y + 0.5 * dt * k2, u, force, bandwidth);
    const Extended k4 = extended_rate(y + dt * k3, u, force, bandwidth);
    y += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  const Extended predicted = model.Ad * y0 + model.Bd * u + model.pd * force + model.gd;
  EXPECT_LT((predicted - y).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PredictionModel, ActuatorRowsAreTheExactLag) {
  const Vector2 bandwidth(200.0, 100.0);
  const double h = 0.004;
  const PredictionModel model = prediction_model(vehicle.linear, bandwidth, h);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(model.Ad(4 + i, 4 + i), std::exp(-bandwidth[i] * h), 1e-15);
    EXPECT_NEAR(model.Bd(4 + i, i), 1.0 - std::exp(-bandwidth[i] * h), 1e-15);
    EXPECT_EQ(model.pd[4 + i], 0.0);
  }
}

TEST(DiscreteRiccati, ScalarCaseHasTheClosedForm) {
  // Only the first state is weighted and driven; the other states are decoupled
  // and stable with zero weight, so P is zero there. For x+ = a x + b u with
  // cost q x^2 + r u^2: P = q + a^2 P - (a b P)^2/(r + b^2 P), the positive root of
  // b^2 P^2 + (r - a^2 r - q b^2) P - q r = 0.
  const double a = 1.2, b = 0.5, q = 2.0, r = 0.3;
  Matrix6 A = Matrix6::Identity() * 0.5;
  A(0, 0) = a;
  Matrix62 B = Matrix62::Zero();
  B(0, 0) = b;
  B(1, 1) = 1.0;
  Matrix6 Q = Matrix6::Zero();
  Q(0, 0) = q;
  const Eigen::Matrix2d R = Eigen::Vector2d(r, 1.0).asDiagonal();
  const Matrix6 P = discrete_riccati(A, B, Q, R, Matrix62::Zero());
  const double p_b = r - a * a * r - q * b * b;
  const double expected = (-p_b + std::sqrt(p_b * p_b + 4.0 * b * b * q * r)) / (2.0 * b * b);
  EXPECT_NEAR(P(0, 0), expected, 1e-10 * expected);
  EXPECT_NEAR(P(1, 1), 0.0, 1e-12);
}

TEST(DiscreteRiccati, SolvesTheEquationWithACrossTerm) {
  const PredictionModel model = prediction_model(vehicle.linear, Vector2(200.0, 200.0), 0.003);
  Matrix6 Q = Matrix6::Zero();
  Q(0, 0) = 1e3;
  Q(1, 1) = 1e2;
  Q.bottomRightCorner<2, 2>() = 4.0 * Eigen::Matrix2d::Identity();
  Matrix62 S = Matrix62::Zero();
  S.bottomRows<2>() = -4.0 * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d R = 5.0 * Eigen::Matrix2d::Identity();
  const Matrix6 P = discrete_riccati(model.Ad, model.Bd, Q, R, S);
  const Matrix62 cross = model.Ad.transpose() * P * model.Bd + S;
  const Matrix6 rhs = Q + model.Ad.transpose() * P * model.Ad -
                      cross * (R + model.Bd.transpose() * P * model.Bd).inverse() * cross.transpose();
  EXPECT_LT((P - rhs).norm(), 1e-9 * P.norm());
  // Stabilising: the closed loop's eigenvalues lie inside the unit circle.
  const Eigen::Matrix<double, 2, 6> K = (R + model.Bd.transpose() * P * model.Bd).inverse() * cross.transpose();
  const Eigen::VectorXcd eigenvalues = (model.Ad - model.Bd * K).eigenvalues();
  EXPECT_LT(eigenvalues.cwiseAbs().maxCoeff(), 1.0);
}

TEST(DiscreteRiccati, RefusesAnUnstabilisablePair) {
  Matrix6 A = Matrix6::Identity();
  A(2, 2) = 1.5;  // unstable, undriven and weighted
  Matrix62 B = Matrix62::Zero();
  B(0, 0) = 1.0;
  Matrix6 Q = Matrix6::Identity();
  EXPECT_THROW(discrete_riccati(A, B, Q, Eigen::Matrix2d::Identity(), Matrix62::Zero()), std::invalid_argument);
}

TEST(ReferenceFeedforward, GivesTheReferenceAccelerations) {
  ManeuverParams maneuver;
  maneuver.pitch_alignment = 0.9;
  for (const double t : {0.3, 0.9, 1.4, 2.5}) {
    const ReferencePoint r = reference_at(maneuver, vehicle.linear.V, t);
    const Deflection u = reference_feedforward(vehicle.linear, r);
    const PlantState x(r.z, r.theta, r.z_dot + vehicle.linear.V * r.theta, r.q);
    const PlantState rate = plant_derivative(vehicle.linear, x, u, 0.0);
    EXPECT_NEAR(rate[0], r.z_dot, 1e-12);
    EXPECT_NEAR(rate[1], r.q, 1e-12);
    EXPECT_NEAR(rate[2] - vehicle.linear.V * rate[1], r.z_ddot, 1e-9);
    EXPECT_NEAR(rate[3], r.q_dot, 1e-9);
  }
  // Level flight: the feedforward is the trim.
  const ReferencePoint level = reference_at(maneuver, vehicle.linear.V, 0.0);
  EXPECT_LT((reference_feedforward(vehicle.linear, level) - trim_deflection(vehicle.linear)).norm(), 1e-14);
}

TEST(RecedingHorizonRun, AnInfeasibleQpEndsTheRunAsDivergedWithTheReason) {
  // The controller is designed for fins limited to +-0.05 rad and 1 rad/s while
  // the plant's are free and start at the trim, 0.099 rad: the first move's
  // bounds, max(-0.05, 0.099 - 0.005) <= u <= min(0.05, 0.099 + 0.005), contradict.
  Scenario s = paper_scenario();
  s.noise.amplitude = 0.0;
  s.controller.type = "receding_horizon";
  ClosedLoop loop(s, [](const ControllerSetup& setup) {
    ActuatorParams tight = setup.actuator;
    tight.fin.max_deflection = 0.05;
    tight.fin.max_rate = 1.0;
    const ControllerSetup designed{setup.vehicle, tight,         setup.maneuver,
                                   setup.params,  setup.sample_time, setup.initial};
    return std::make_unique<RecedingHorizonController>(designed);
  });
  const Metrics m = loop.simulator().run().metrics;
  EXPECT_TRUE(m.diverged);
  EXPECT_DOUBLE_EQ(m.diverged_at, 0.0);
  EXPECT_EQ(m.stop_reason, "controller: receding horizon: the QP ended infeasible");
}

TEST(RecedingHorizonRun, AHorizonTooLongForDoublePrecisionSaysToShortenIt) {
  Scenario s = paper_scenario();
  s.noise.amplitude = 0.0;
  s.simulation.duration = 0.01;
  s.controller.type = "receding_horizon";
  s.controller.receding_horizon.horizon = 0.6;
  EXPECT_FALSE(simulate(s).metrics.diverged);
  // The unstable pitch mode grows by e^(15.5 * 1.5) over this horizon.
  s.controller.receding_horizon.horizon = 1.5;
  const Metrics m = simulate(s).metrics;
  EXPECT_TRUE(m.diverged);
  EXPECT_EQ(m.stop_reason,
            "controller: receding horizon: the QP ended not_convex: its Hessian is numerically "
            "indefinite, as a long horizon (1.5 s) makes it for this open-loop unstable vehicle; shorten "
            "controller.receding_horizon.horizon");
}

}  // namespace
