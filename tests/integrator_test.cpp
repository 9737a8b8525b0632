#include "supercav/integrator.hpp"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace supercav;
using State = Eigen::Vector2d;

TEST(Rk4, OneStepOfLinearDecayIsTheFourthOrderTaylorPolynomial) {
  // y' = -y: one RK4 step multiplies by 1 - h + h^2/2 - h^3/6 + h^4/24.
  const double h = 0.1;
  const State y(1.0, 2.0);
  const auto f = [](double, const State& v) { return State(-v); };
  const State next = rk4_step(y, State(f(0.0, y)), h, f);
  const double factor = 1.0 - h + h * h / 2.0 - h * h * h / 6.0 + h * h * h * h / 24.0;
  EXPECT_NEAR(next[0], factor, 1e-15);
  EXPECT_NEAR(next[1], 2.0 * factor, 1e-15);
}

TEST(Rk4, StageTimesIntegrateACubicInTimeExactly) {
  // y' = 4 (t0 + c h)^3 from t0 = 1: Simpson's rule is exact for cubics.
  const double t0 = 1.0, h = 0.5;
  const auto f = [&](double c, const State&) {
    const double t = t0 + c * h;
    return State(4.0 * t * t * t, 0.0);
  };
  const State next = rk4_step(State::Zero().eval(), State(f(0.0, State::Zero())), h, f);
  EXPECT_NEAR(next[0], std::pow(t0 + h, 4) - std::pow(t0, 4), 1e-13);
}

}  // namespace
