#include "supercav/loop_analysis.hpp"

#include "supercav/analysis.hpp"
#include "supercav/boundary.hpp"
#include "supercav/feedback_linearizing_controller.hpp"
#include "supercav/linear_systems.hpp"
#include "supercav/reference.hpp"
#include "supercav/scenario.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

namespace {

using namespace supercav;
using Complex = std::complex<double>;
constexpr double pi = std::numbers::pi;

TEST(ZeroOrderHold, ScalarLagHasTheClosedForm) {
  const double a = -3.0, T = 0.2;
  const ZeroOrderHold hold = zero_order_hold(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, 2.0), T);
  EXPECT_NEAR(hold.Phi(0, 0), std::exp(a * T), 1e-15);
  EXPECT_NEAR(hold.Gamma(0, 0), 2.0 * (std::exp(a * T) - 1.0) / a, 1e-15);
}

TEST(ZeroOrderHold, DoubleIntegratorHasTheClosedForm) {
  MatrixXd F(2, 2), G(2, 1);
  F << 0, 1, 0, 0;
  G << 0, 1;
  const double T = 0.3;
  const ZeroOrderHold hold = zero_order_hold(F, G, T);
  EXPECT_NEAR(hold.Phi(0, 1), T, 1e-15);
  EXPECT_NEAR(hold.Gamma(0, 0), T * T / 2.0, 1e-15);
  EXPECT_NEAR(hold.Gamma(1, 0), T, 1e-15);
  EXPECT_THROW(zero_order_hold(F, G, 0.0), std::invalid_argument);
}

// L(z) = k / (z - p): closed loop x+ = (p - k) x, stable for gain factors g with
// |p - g k| < 1, i.e. g < (1 + p) / k; the phase crossover is at z = -1 and the
// gain crossover where |z - p| = k.
BrokenLoop first_order_loop(double p, double k, double T) {
  return {MatrixXd::Constant(1, 1, p), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, -k), T};
}

TEST(LoopMargins, FirstOrderLoopMatchesTheHandWorkedValues) {
  const double p = 0.5, k = 0.9, T = 0.01;
  const LoopMargins m = loop_margins(first_order_loop(p, k, T));
  EXPECT_EQ(m.gain_margin_lower, 0.0);
  ASSERT_TRUE(m.gain_margin_upper);
  EXPECT_NEAR(*m.gain_margin_upper, (1.0 + p) / k, 1e-9);
  // |e^(j theta) - p|^2 = 1 - 2 p cos(theta) + p^2 = k^2.
  const double theta = std::acos((1.0 + p * p - k * k) / (2.0 * p));
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  EXPECT_NEAR(m.gain_crossovers[0].frequency, theta / T, 1e-6);
  const double arg_L = -std::arg(std::polar(1.0, theta) - p);
  const double pm = pi + arg_L;
  EXPECT_NEAR(*m.phase_margin_deg, pm * 180.0 / pi, 1e-6);
  EXPECT_NEAR(*m.delay_margin_s, pm / (theta / T), 1e-8);
}

TEST(LoopMargins, NoGainCrossoverMeansNoPhaseMargin) {
  const LoopMargins m = loop_margins(first_order_loop(0.5, 0.3, 0.01));
  EXPECT_FALSE(m.phase_margin_deg);
  EXPECT_FALSE(m.delay_margin_s);
  EXPECT_NEAR(*m.gain_margin_upper, 1.5 / 0.3, 1e-9);
}

// The four slow roots as two pairs (a double root splits like the square root of
// a perturbation): the pairs' sums and products against s^2 + k111 s + k110 and
// s^2 + k221 s + k220.
void expect_tracking_pairs(std::vector<Complex> slow, double tol) {
  ASSERT_EQ(slow.size(), 4u);
  std::sort(slow.begin(), slow.end(), [](const Complex& a, const Complex& b) { return a.real() > b.real(); });
  const TrackingGains k;
  EXPECT_NEAR((slow[0] + slow[1]).real(), -k.k111, tol * k.k111);
  EXPECT_NEAR((slow[0] * slow[1]).real(), k.k110, tol * k.k110);
  EXPECT_NEAR((slow[2] + slow[3]).real(), -k.k221, tol * k.k221);
  EXPECT_NEAR((slow[2] * slow[3]).real(), k.k220, tol * k.k220);
}

// The vehicle's loop at the paper's settings, analysed once.
class PaperLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    vehicle_ = new Vehicle(make_vehicle(VehicleParams{}));
    loop_ = new LoopAnalysis(analyze_loop(vehicle_->linear, TrackingGains{}, LoopSettings{}));
  }
  static void TearDownTestSuite() {
    delete loop_;
    delete vehicle_;
  }
  static const LoopAnalysis& loop() { return *loop_; }
  static const Vehicle& vehicle() { return *vehicle_; }
  static BrokenLoop broken(int channel) {
    return break_loop(loop().hold.Phi, loop().hold.Gamma, loop().K, channel, loop().settings.sample_time);
  }

 private:
  static inline Vehicle* vehicle_ = nullptr;
  static inline LoopAnalysis* loop_ = nullptr;
};

TEST_F(PaperLoop, LawEqualsTheCanonicalFormRoute) {
  // K_x = (D^-1 K - F_inv) T_c from the general feedback linearisation.
  const VehicleAnalysis a = analyze(paper_scenario());
  const MatrixXd expected = (a.linearisation.D_inverse * a.gain_matrix - a.linearisation.F) * a.canonical.T;
  EXPECT_LT((loop().law.K_x - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((loop().law.trim - trim_deflection(vehicle().linear)).norm(), 1e-12);
}

TEST_F(PaperLoop, LawEqualsTheControllerInFreeFlight) {
  ManeuverParams maneuver;
  ControllerParams params;
  params.planing_compensation = false;
  const ActuatorParams actuators;
  FeedbackLinearizingController controller({vehicle(), actuators, maneuver, params, 1e-4, {PlantState::Zero(), Deflection::Zero()}});
  const PlantState x(0.01, -0.002, 0.3, -0.1);
  const double t = 0.7;
  const ReferencePoint ref = reference_at(maneuver, vehicle().params.V, t);
  const TrackingGains k;
  const Eigen::Vector2d r(ref.z_ddot + k.k110 * ref.z + k.k111 * ref.z_dot,
                          ref.q_dot + k.k220 * ref.theta + k.k221 * ref.q);
  const Eigen::Vector2d expected = loop().law.K_x * x + loop().law.reference_gain * r + loop().law.trim;
  const Deflection command = controller.compute(t, {x, trim_deflection(vehicle().linear)}, ref);
  EXPECT_LT((command - expected).norm(), 1e-9 * expected.norm());
}

TEST_F(PaperLoop, FastActuatorsGiveBackTheTrackingPoles) {
  // With 1e6 rad/s actuators the continuous loop has the poles of eq. 40 and two
  // near -1e6.
  const LoopAnalysis fast = analyze_loop(vehicle().linear, TrackingGains{}, {.bandwidths = {1e6, 1e6}});
  std::vector<Complex> slow;
  for (const Complex& s : fast.continuous_eigenvalues) {
    if (std::abs(s) < 1e3) slow.push_back(s);
  }
  expect_tracking_pairs(slow, 1e-3);
}

TEST_F(PaperLoop, SampledEigenvaluesApproachTheContinuousOnesAsTheSampleShrinks) {
  const LoopAnalysis fine = analyze_loop(vehicle().linear, TrackingGains{}, {.sample_time = 1e-7});
  for (std::size_t i = 0; i < fine.equivalent_s.size(); ++i) {
    const Complex s = fine.equivalent_s[i];
    double nearest = 1e300;
    for (const Complex& c : fine.continuous_eigenvalues) nearest = std::min(nearest, std::abs(s - c));
    EXPECT_LT(nearest, 1e-3 * std::abs(s)) << s;
  }
}

TEST_F(PaperLoop, IsStableWithMarginsForBothInputs) {
  ASSERT_TRUE(loop().stable);
  ASSERT_EQ(loop().margins.size(), 2u);
  EXPECT_EQ(loop().margins[0].input, "fin");
  EXPECT_EQ(loop().margins[1].input, "cavitator");
  ASSERT_TRUE(loop().disk);
  for (const InputMargins& m : loop().margins) {
    EXPECT_TRUE(m.classical.phase_margin_deg) << m.input;
    EXPECT_TRUE(m.classical.delay_margin_s) << m.input;
    // The multi-input disk holds in both inputs at once: it cannot be wider than
    // either input's own.
    EXPECT_LE(loop().disk->alpha, m.disk.alpha * (1.0 + 1e-6)) << m.input;
  }
}

TEST_F(PaperLoop, GainMarginsAgreeWithEigenvaluesOfTheLoopWithAGainInserted) {
  for (int channel = 0; channel < 2; ++channel) {
    const BrokenLoop b = broken(channel);
    const LoopMargins& m = loop().margins[channel].classical;
    const GainRange range = stable_gain_range(b);
    EXPECT_NEAR(range.lower, m.gain_margin_lower, 1e-6 * std::max(1.0, m.gain_margin_lower)) << channel;
    ASSERT_EQ(range.upper.has_value(), m.gain_margin_upper.has_value()) << channel;
    if (range.upper) EXPECT_NEAR(*range.upper, *m.gain_margin_upper, 1e-6 * *m.gain_margin_upper) << channel;
    // At each phase crossover the loop with that gain has the eigenvalue e^(j omega T).
    for (const PhaseCrossover& p : m.phase_crossovers) {
      const Eigen::VectorXcd z = Eigen::EigenSolver<MatrixXd>(b.A + p.gain_factor * b.B * b.C).eigenvalues();
      const Complex target = std::polar(1.0, p.frequency * b.T);
      double nearest = 1e300;
      for (Eigen::Index i = 0; i < z.size(); ++i) nearest = std::min(nearest, std::abs(z(i) - target));
      EXPECT_LT(nearest, 1e-6 * std::max(1.0, z.cwiseAbs().maxCoeff())) << channel << " at " << p.frequency;
    }
  }
}

TEST_F(PaperLoop, PhaseMarginPutsAnEigenvalueOnTheUnitCircle) {
  for (int channel = 0; channel < 2; ++channel) {
    const BrokenLoop b = broken(channel);
    for (const GainCrossover& c : loop().margins[channel].classical.gain_crossovers) {
      // A phase lag phi = pi + arg L at the crossover: closing through e^(-j phi).
      const double phi = c.delay_s * c.frequency;
      const Eigen::MatrixXcd closed = b.A.cast<Complex>() + std::polar(1.0, -phi) * (b.B * b.C).cast<Complex>();
      const Eigen::VectorXcd z = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(closed).eigenvalues();
      const Complex target = std::polar(1.0, c.frequency * b.T);
      double nearest = 1e300;
      for (Eigen::Index i = 0; i < z.size(); ++i) nearest = std::min(nearest, std::abs(z(i) - target));
      EXPECT_LT(nearest, 1e-6) << channel << " at " << c.frequency;
    }
  }
}

TEST_F(PaperLoop, DelayMarginAgreesWithEigenvaluesOfTheLoopWithADelayInserted) {
  const double T = loop().settings.sample_time;
  for (int channel = 0; channel < 2; ++channel) {
    const double margin = *loop().margins[channel].classical.delay_margin_s;
    const auto stable = [&](double d) {
      return spectral_radius(sampled_loop_with_input_delay(loop().plant.F, loop().plant.G, loop().K, T, channel, d)) <
             1.0;
    };
    // Whole samples: e^(-j omega n T) = z^-n exactly, so the count is exact.
    const double samples = margin / T;
    EXPECT_TRUE(stable(std::floor(samples) * T)) << channel;
    EXPECT_FALSE(stable(std::ceil(samples) * T)) << channel;
    // A fractional delay of the held command differs from e^(-j omega d) by
    // O((omega T)^2), about 1e-3 at the crossovers (omega T ~ 0.03).
    const auto bracket = bisect_stability(stable, 0.0, 2.0 * margin, 1e-9);
    ASSERT_TRUE(bracket) << channel;
    EXPECT_NEAR(bracket->from_side, margin, 2e-3 * margin) << channel;
  }
}

TEST(LoopWithInputDelay, ZeroDelayIsTheSampledLoopAndOneSampleIsAHandBuiltShift) {
  const Vehicle vehicle = make_vehicle(VehicleParams{});
  const LoopAnalysis loop = analyze_loop(vehicle.linear, TrackingGains{}, {});
  const double T = loop.settings.sample_time;
  const MatrixXd zero = sampled_loop_with_input_delay(loop.plant.F, loop.plant.G, loop.K, T, 1, 0.0);
  ASSERT_EQ(zero.rows(), 6);
  EXPECT_LT((zero - loop.closed_loop).norm(), 1e-12 * loop.closed_loop.norm());
  // One sample: xi+ = (Phi + Gamma_0 K_0) xi + Gamma_1 u1_(k-1), u1_(k-1)+ = K_1 xi.
  const MatrixXd one = sampled_loop_with_input_delay(loop.plant.F, loop.plant.G, loop.K, T, 1, T);
  ASSERT_EQ(one.rows(), 7);
  MatrixXd expected = MatrixXd::Zero(7, 7);
  expected.topLeftCorner(6, 6) = loop.hold.Phi + loop.hold.Gamma.col(0) * loop.K.row(0);
  expected.block(0, 6, 6, 1) = loop.hold.Gamma.col(1);
  expected.block(6, 0, 1, 6) = loop.K.row(1);
  EXPECT_LT((one - expected).norm(), 1e-9 * expected.norm());
}

TEST(DiskMargin, DecoupledInputsGiveTheSmallerSingleInputDisk) {
  // Two independent first-order loops: mu of a diagonal matrix is its largest entry.
  MatrixXd Phi = MatrixXd::Zero(2, 2), Gamma = MatrixXd::Identity(2, 2), K = MatrixXd::Zero(2, 2);
  Phi(0, 0) = 0.5, Phi(1, 1) = 0.2;
  K(0, 0) = -0.9, K(1, 1) = -0.6;
  const double T = 0.01;
  const DiskMargin both = disk_margin(Phi, Gamma, K, T);
  const DiskMargin first = disk_margin(Phi.topLeftCorner(1, 1), Gamma.topLeftCorner(1, 1), K.topLeftCorner(1, 1), T);
  const DiskMargin second = disk_margin(Phi.bottomRightCorner(1, 1), Gamma.bottomRightCorner(1, 1),
                                        K.bottomRightCorner(1, 1), T);
  EXPECT_NEAR(both.alpha, std::min(first.alpha, second.alpha), 1e-6);
}

TEST(DiskMargin, SingleInputDiskLiesInsideTheClassicalMargins) {
  const BrokenLoop b = first_order_loop(0.5, 0.9, 0.01);
  const DiskMargin disk = disk_margin(b.A, b.B, b.C, b.T);
  const LoopMargins classical = loop_margins(b);
  EXPECT_GE(disk.gain_lower, classical.gain_margin_lower);
  ASSERT_TRUE(disk.gain_upper);
  EXPECT_LE(*disk.gain_upper, *classical.gain_margin_upper + 1e-9);
  EXPECT_LE(disk.phase_deg, *classical.phase_margin_deg + 1e-9);
  // Closed form: alpha = 1 / max_theta |1/(1 + L) - 1/2|, L = k/(z - p).
  double peak = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const Complex z = std::polar(1.0, pi * i / 200000.0);
    peak = std::max(peak, std::abs(1.0 / (1.0 + 0.9 / (z - 0.5)) - 0.5));
  }
  EXPECT_NEAR(disk.alpha, 1.0 / peak, 1e-6);
}

TEST(BisectStability, FindsAStepAndReportsNoneWhenBothEndsAgree) {
  const auto stable = [](double x) { return x > 141.25; };
  const auto bracket = bisect_stability(stable, 1.0, 1e4, 1e-9);
  ASSERT_TRUE(bracket);
  EXPECT_NEAR(bracket->to_side, 141.25, 1e-6);
  EXPECT_LE(bracket->from_side, 141.25);
  EXPECT_FALSE(bisect_stability(stable, 200.0, 1e4));
}

TEST(NearestStabilityChange, FindsTheChangeNearestTheStartAndAWindowABisectionMisses) {
  // Stable except on (300, 340), wider than a scan step of 12 %, and above 2000:
  // a bisection of [200, 1000] sees two stable ends and reports nothing.
  const auto stable = [](double x) { return !(x > 300.0 && x < 340.0) && x < 2000.0; };
  EXPECT_FALSE(bisect_stability(stable, 200.0, 1000.0));
  EXPECT_TRUE(nearest_stability_change(stable, 200.0, 1000.0));
  const auto up = nearest_stability_change(stable, 200.0, 1e4, 20, 1e-9);
  ASSERT_TRUE(up);
  EXPECT_NEAR(up->to_side, 300.0, 1e-6);
  EXPECT_LE(up->from_side, 300.0);
  const auto beyond = nearest_stability_change(stable, 400.0, 1e4, 20, 1e-9);
  ASSERT_TRUE(beyond);
  EXPECT_NEAR(beyond->to_side, 2000.0, 1e-5);
  // Downwards from inside the window: its lower edge.
  const auto down = nearest_stability_change(stable, 320.0, 1.0, 20, 1e-9);
  ASSERT_TRUE(down);
  EXPECT_NEAR(down->to_side, 300.0, 1e-6);
  EXPECT_FALSE(nearest_stability_change(stable, 200.0, 1.0));
  // A range whose ratio overflows a double is scanned all the same.
  const auto wide = nearest_stability_change([](double x) { return x > 141.25; }, 1e4, 5e-324, 20, 1e-9);
  ASSERT_TRUE(wide);
  EXPECT_NEAR(wide->to_side, 141.25, 1e-6);
}

TEST(NearestStabilityChange, AsksEveryValueOnce) {
  // Each answer is an eigenvalue problem in the loop analysis; the scan's
  // points are the bisection's ends and are not asked again.
  std::vector<double> asked;
  const auto stable = [&](double x) {
    asked.push_back(x);
    return x > 141.25;
  };
  ASSERT_TRUE(nearest_stability_change(stable, 1e4, 1.0, 20, 1e-9));
  std::sort(asked.begin(), asked.end());
  EXPECT_EQ(std::adjacent_find(asked.begin(), asked.end()), asked.end());
}

TEST(LoopAnalysis, ARangeEndAtOrBeyondTheStartSearchesNothingThatWay) {
  const Vehicle vehicle = make_vehicle(VehicleParams{});
  LoopSettings settings;
  settings.bandwidth_from = 500.0;  // above the configured 200 rad/s
  settings.sample_time_to = settings.sample_time;
  const LoopAnalysis loop = analyze_loop(vehicle.linear, TrackingGains{}, settings);
  EXPECT_FALSE(loop.boundaries[1].down.value);
  EXPECT_EQ(loop.boundaries[1].down.reason, "nothing to search: the range ends at 500, on the other side of 200");
  EXPECT_EQ(loop.boundaries[3].parameter, "sample_time");
  EXPECT_FALSE(loop.boundaries[3].up.value);
  EXPECT_EQ(loop.boundaries[3].up.reason, "nothing to search: the range ends at the configured 0.0001");
  // The other side is searched as usual.
  ASSERT_TRUE(loop.boundaries[2].up.value);
  EXPECT_GT(*loop.boundaries[2].up.value, 200.0);
}

TEST_F(PaperLoop, BoundariesBracketTheNearestStabilityChangeOnBothSides) {
  const double T = loop().settings.sample_time;
  const Eigen::Vector2d w = loop().settings.bandwidths;
  for (const LoopBoundary& b : loop().boundaries) {
    const auto check = [&](double value) {
      if (b.parameter == "bandwidth") return sampled_loop_stable(vehicle().linear, TrackingGains{}, {value, value}, T);
      if (b.parameter == "fin_bandwidth") return sampled_loop_stable(vehicle().linear, TrackingGains{}, {value, w[1]}, T);
      if (b.parameter == "cavitator_bandwidth") {
        return sampled_loop_stable(vehicle().linear, TrackingGains{}, {w[0], value}, T);
      }
      return sampled_loop_stable(vehicle().linear, TrackingGains{}, w, value);
    };
    ASSERT_TRUE(b.start_stable) << b.parameter;
    for (const StabilitySearch* side : {&b.down, &b.up}) {
      if (!side->value) {
        // No change of stability in the range: the far end agrees, and the reason says so.
        EXPECT_NE(side->reason.find("the loop is stable from"), std::string::npos) << b.parameter;
        EXPECT_TRUE(check(side->to)) << b.parameter;
        continue;
      }
      const double stable = *side->value, unstable = *side->unstable_side;
      EXPECT_LT(std::abs(stable - unstable), 1e-5 * stable) << b.parameter;
      EXPECT_EQ(side == &b.down, stable < b.start) << b.parameter;
      EXPECT_TRUE(check(stable)) << b.parameter;
      EXPECT_FALSE(check(unstable)) << b.parameter;
      // Nearest: the loop is stable all the way from the configured value.
      for (double f = 0.05; f < 1.0; f += 0.05) EXPECT_TRUE(check(b.start + f * (stable - b.start)));
    }
  }
}

// With the fin at 200 rad/s, a cavitator actuator faster than about 215 rad/s
// loses the loop: the upper boundary of its bandwidth, which a search towards
// slower actuators alone does not see.
TEST_F(PaperLoop, AFasterCavitatorActuatorAloneLosesTheLoop) {
  const LoopBoundary& cavitator = loop().boundaries[2];
  ASSERT_EQ(cavitator.parameter, "cavitator_bandwidth");
  ASSERT_TRUE(cavitator.up.value);
  EXPECT_GT(*cavitator.up.value, 200.0);
  EXPECT_LT(*cavitator.up.value, 250.0);
  EXPECT_FALSE(sampled_loop_stable(vehicle().linear, TrackingGains{}, {200.0, 300.0}, loop().settings.sample_time));
  ASSERT_TRUE(cavitator.down.value);
  EXPECT_LT(*cavitator.down.value, 200.0);
}

TEST_F(PaperLoop, BodeCsvHasAHeaderAndOneRowPerFrequency) {
  const auto points = bode_points(loop(), 1.0, 10);
  const std::string csv = bode_csv(points);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frequency_rad_s,fin_magnitude_db,fin_phase_deg,cavitator_magnitude_db,cavitator_phase_deg");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), points.size() + 1);
  EXPECT_DOUBLE_EQ(points.back().frequency, pi / loop().settings.sample_time);
}

// A state pair in bottom (s = +1) or top (s = -1) planing with immersion h and
// contact angle alpha: delayed state zero, theta = s alpha, z = s (h + gap) - L theta.
std::pair<PlantState, PlantState> contact_states(const Vehicle& v, double s, const FrozenContact& c) {
  const double theta = s * c.angle;
  const PlantState x(s * (c.immersion + v.cavity.nominal_gap) - v.params.L * theta, theta, 0.0, 0.0);
  return {x, PlantState::Zero()};
}

// The analysis' frozen contact (h0, alpha0 in the contact's sign) has the same
// gradient on either wall.
TEST(FrozenContact, GradientMatchesFiniteDifferencesOfThePlaningForceOnBothWalls) {
  const Vehicle v = make_vehicle(VehicleParams{});
  const FrozenContact contact{0.02, 0.03};
  const PlaningForceGradient g = planing_force_gradient(v.params, v.cavity.nominal_gap, contact.immersion, contact.angle);
  for (double s : {1.0, -1.0}) {
    const auto [x, x_delayed] = contact_states(v, s, contact);
    const auto force = [&](const PlantState& now, const PlantState& delayed) {
      return planing_contact(v.params, now, delayed, v.cavity.nominal_gap).force;
    };
    ASSERT_NEAR(planing_contact(v.params, x, x_delayed, v.cavity.nominal_gap).immersion, contact.immersion, 1e-12);
    for (int i = 0; i < 4; ++i) {
      const double step = i == 2 ? 1e-4 : 1e-7;
      const PlantState e = PlantState::Unit(i) * step;
      const double now = (force(x + e, x_delayed) - force(x - e, x_delayed)) / (2.0 * step);
      const double delayed = (force(x, x_delayed + e) - force(x, x_delayed - e)) / (2.0 * step);
      EXPECT_NEAR(g.d_state(i), now, 1e-5 * (1.0 + std::abs(now))) << s << " state " << i;
      EXPECT_NEAR(g.d_delayed(i), delayed, 1e-5 * (1.0 + std::abs(delayed))) << s << " state " << i;
    }
  }
  EXPECT_EQ(planing_force_gradient(v.params, v.cavity.nominal_gap, 0.0, 0.03).d_state, PlantState::Zero());
}

TEST(PlaningLoop, WithoutPlaningStiffnessItIsTheContinuousFreeFlightLoop) {
  const Vehicle v = make_vehicle(VehicleParams{});
  const Eigen::Vector2d w(200.0, 150.0);
  const DelaySystem system = planing_loop_system(v.linear, TrackingGains{}, PlaningForceGradient{}, w, v.delay,
                                                 1.3 * v.delay, true);
  const auto roots = rightmost_roots(system, 6);
  const LoopAnalysis loop = analyze_loop(v.linear, TrackingGains{}, {.bandwidths = w});
  ASSERT_EQ(roots.size(), 6u);
  for (const Complex& r : roots) {
    double nearest = 1e300;
    for (const Complex& c : loop.continuous_eigenvalues) nearest = std::min(nearest, std::abs(r - c));
    EXPECT_LT(nearest, 1e-6 * std::abs(r)) << r;
  }
}

TEST(PlaningLoop, ExactDelayAndFastActuatorsCancelThePlaningForce) {
  // tau_hat = tau and 1e7 rad/s actuators: the rightmost roots are the tracking
  // poles. The residual lag matters more than in free flight because a root s in
  // the left half-plane sees the delayed terms amplified by e^(-s tau) (121 at -200).
  const Vehicle v = make_vehicle(VehicleParams{});
  PlaningLoopSettings settings;
  settings.contact = {0.025, 0.05};
  settings.bandwidths = {1e7, 1e7};
  settings.roots = 4;
  const PlaningLoopAnalysis a = analyze_planing_loop(v, TrackingGains{}, settings);
  expect_tracking_pairs(a.roots, 1e-2);
  EXPECT_TRUE(a.stable);
}

// The predicted actuator boundary against `supercav boundary` on the noise-free
// paper run. The prediction is the free-flight loop's; the run also planes (28 %
// of the time), and the wall contact holds a slowly growing free-flight
// oscillation in check, so runs track somewhat below the linear boundary (137.6
// against 151.0 rad/s today). Tolerance: the simulated boundary lies at or below
// the predicted one (1 % for the bisections' brackets) and at most 15 % below.
TEST(LoopBoundary, PredictedActuatorBoundaryBoundsTheSimulatedOne) {
  const Scenario scenario = load_scenario(std::filesystem::path(SUPERCAV_SOURCE_DIR) / "scenarios/no_noise.toml");
  const Vehicle v = make_vehicle(scenario.vehicle, scenario.transom_radius);
  const LoopAnalysis loop = analyze_loop(v.linear, scenario.controller.gains,
                                         {.sample_time = controller_sample_time(scenario)});
  const LoopBoundary& predicted = loop.boundaries.front();
  ASSERT_EQ(predicted.parameter, "bandwidth");
  ASSERT_TRUE(predicted.down.value);
  BoundarySearch search;
  search.key = "actuator.bandwidth";
  search.from = 100.0;
  search.to = 200.0;
  search.tolerance = 0.5;
  const BoundaryResult simulated = find_tracking_boundary(scenario, "no_noise.toml", search);
  EXPECT_LE(simulated.boundary, 1.01 * *predicted.down.value);
  EXPECT_GE(simulated.boundary, 0.85 * *predicted.down.value);
}

}  // namespace
