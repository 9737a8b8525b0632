#include "supercav/vehicle.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace {

using namespace supercav;

// Integrates the cone-plus-cylinder body (cone over the first third, uniform
// density) by the midpoint rule, per unit rho*pi*R^2*L with m = 1, L = 1, R = r.
struct BodyIntegrals {
  double mass, first_moment, inertia_about_nose;
};

BodyIntegrals integrate_body(double radius, int slices) {
  BodyIntegrals b{0, 0, 0};
  const double dx = 1.0 / slices;
  for (int i = 0; i < slices; ++i) {
    const double x = (i + 0.5) * dx;
    const double r = x < 1.0 / 3.0 ? radius * 3.0 * x : radius;
    const double area = r * r / (radius * radius);  // section area / (pi R^2)
    // A disc of radius r about a transverse axis through its centre: r^2/4 per area.
    b.mass += area * dx;
    b.first_moment += area * x * dx;
    b.inertia_about_nose += area * (x * x + r * r / 4.0) * dx;
  }
  return b;
}

TEST(Body, IntegratedMassPropertiesMatchTheClosedForms) {
  const double radius = 0.05;
  const BodyIntegrals b = integrate_body(radius, 200000);
  EXPECT_NEAR(b.mass, 7.0 / 9.0, 1e-9);
  EXPECT_NEAR(b.first_moment / b.mass, 17.0 / 28.0, 1e-9);
  EXPECT_NEAR(b.first_moment, 17.0 / 36.0, 1e-9);
  // The R^2 part of the inertia: 11/60 of R^2.
  const double length_part = b.inertia_about_nose - 11.0 / 60.0 * radius * radius;
  EXPECT_NEAR(length_part, 133.0 / 405.0, 1e-9);
  const BodyIntegrals thin = integrate_body(1e-6, 200000);
  EXPECT_NEAR((b.inertia_about_nose - thin.inertia_about_nose) / (radius * radius), 11.0 / 60.0, 1e-6);
}

TEST(Vehicle, ForceCoefficientAndDelay) {
  const VehicleParams p;
  EXPECT_NEAR(force_coefficient(p), 0.5 * 0.82 * 1.03 * std::pow(0.0191 / 0.0508, 2), 1e-15);
  EXPECT_DOUBLE_EQ(cavity_delay(p), 0.024);
  EXPECT_NEAR(force_scale(p), 1000.0 * std::numbers::pi * 0.0508 * 0.0508 * 1.8, 1e-9);
}

TEST(Cavity, LogvinovichProfileAtTheTransom) {
  const CavityGeometry c = cavity_geometry(VehicleParams{});
  EXPECT_NEAR(c.half_length, 0.0191 * (1.92 / 0.03 - 3.0), 1e-12);
  EXPECT_NEAR(c.transom_radius, 0.090175, 5e-7);
  EXPECT_NEAR(c.nominal_gap, 0.039375, 5e-7);
  EXPECT_DOUBLE_EQ(cavity_geometry(VehicleParams{}, 0.07).nominal_gap, 0.07 - 0.0508);
}

TEST(LinearModel, GravityOnlyTranslatesTheBody) {
  const LinearModel lm = linear_model(VehicleParams{});
  EXPECT_NEAR(lm.gv[0], 9.81, 1e-12);
  EXPECT_NEAR(lm.gv[1], 0.0, 1e-12);
}

TEST(LinearModel, OpenLoopEigenvalues) {
  const LinearModel lm = linear_model(VehicleParams{});
  Eigen::EigenSolver<Matrix4> solver(lm.A);
  std::vector<double> re;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(solver.eigenvalues()[i].imag(), 0.0, 1e-9);
    re.push_back(solver.eigenvalues()[i].real());
  }
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -31.197, 1e-3);
  EXPECT_NEAR(re[1], 0.0, 1e-9);
  EXPECT_NEAR(re[2], 0.0, 1e-9);
  EXPECT_NEAR(re[3], 15.546, 1e-3);
}

TEST(LinearModel, FourStateMatricesEmbedTheWqPart) {
  const LinearModel lm = linear_model(VehicleParams{});
  EXPECT_EQ(lm.A(0, 1), -75.0);
  EXPECT_EQ(lm.A(0, 2), 1.0);
  EXPECT_EQ(lm.A(1, 3), 1.0);
  EXPECT_TRUE((lm.A.bottomRightCorner<2, 2>().isApprox(lm.M.inverse() * lm.A_wq)));
  EXPECT_TRUE(lm.B.topRows<2>().isZero());
  EXPECT_TRUE((lm.B.bottomRows<2>().isApprox(lm.M.inverse() * lm.B_wq)));
}

TEST(Trim, HoldsLevelFlight) {
  const LinearModel lm = linear_model(VehicleParams{});
  const Deflection u = trim_deflection(lm);
  EXPECT_NEAR(u[0], 0.099326, 5e-7);
  EXPECT_NEAR(u[1], 0.032135, 5e-7);
  EXPECT_TRUE((lm.b * u + lm.gv).isZero(1e-12));
}

}  // namespace
