#include "supercav/analysis.hpp"
#include "supercav/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using namespace supercav;

Scenario scenario_with(std::vector<Override> overrides) {
  return load_scenario(std::nullopt, overrides);
}

const Claim& claim(const VehicleAnalysis& a, const std::string& id) {
  for (const Claim& c : a.claims) {
    if (c.id == id) return c;
  }
  throw std::runtime_error("no claim " + id);
}

// Every number in the JSON tree must be finite: an undefined step is null.
void expect_all_finite(const nlohmann::ordered_json& j, const std::string& path) {
  if (j.is_number_float()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << path;
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) expect_all_finite(j[i], path + "[" + std::to_string(i) + "]");
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) expect_all_finite(value, path + "." + key);
  }
}

void expect_shape(const nlohmann::ordered_json& m, std::size_t rows, std::size_t cols, const std::string& name) {
  ASSERT_TRUE(m.is_array()) << name;
  ASSERT_EQ(m.size(), rows) << name;
  for (const auto& row : m) {
    ASSERT_TRUE(row.is_array()) << name;
    EXPECT_EQ(row.size(), cols) << name;
  }
}

class DefaultVehicle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { analysis_ = new VehicleAnalysis(analyze(paper_scenario())); }
  static void TearDownTestSuite() { delete analysis_; }
  static const VehicleAnalysis& a() { return *analysis_; }

 private:
  static inline VehicleAnalysis* analysis_ = nullptr;
};

TEST_F(DefaultVehicle, RelativeDegreeIsTwoTwoInEveryMode) {
  ASSERT_TRUE(a().relative_degree.defined) << a().relative_degree.reason;
  EXPECT_EQ(a().relative_degree.orders, (std::vector<std::optional<int>>{2, 2}));
  ASSERT_EQ(a().modes.size(), 3u);
  for (const ModeRelativeDegree& m : a().modes) {
    EXPECT_EQ(m.samples, 48);
    EXPECT_TRUE(m.defined_everywhere) << m.reason;
    EXPECT_TRUE(m.constant);
    EXPECT_EQ(m.orders, (std::vector<std::optional<int>>{2, 2}));
    // The planing force enters only w' and q', so L_g L_f h is CAB in every mode.
    EXPECT_LT(m.decoupling_deviation, 1e-8);
  }
  EXPECT_TRUE(a().relative_degree.decoupling.isApprox(a().vehicle.linear.b, 1e-12));
}

TEST_F(DefaultVehicle, SampleStatesLieInTheirModes) {
  for (PlaningMode mode : {PlaningMode::free_flight, PlaningMode::bottom_planing, PlaningMode::top_planing}) {
    for (const ModeSample& s : mode_sample_states(a().vehicle, mode)) {
      const PlaningContact contact = planing_contact(a().vehicle.params, s.x, s.x_delayed, a().vehicle.cavity.nominal_gap);
      EXPECT_EQ(contact.mode, mode);
      if (mode != PlaningMode::free_flight) {
        EXPECT_GE(contact.immersion, 0.001 - 1e-12);
        EXPECT_NE(contact.force, 0.0);  // the samples really exercise the planing force
      }
    }
  }
}

TEST_F(DefaultVehicle, OpenLoopAndKalmanRank) {
  const auto& ev = a().open_loop_eigenvalues;
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_NEAR(ev[0].real(), -31.197, 1e-3);
  EXPECT_NEAR(std::abs(ev[1]), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(ev[2]), 0.0, 1e-9);
  EXPECT_NEAR(ev[3].real(), 15.546, 1e-3);
  EXPECT_EQ(a().kalman_rank, 4);
}

TEST_F(DefaultVehicle, CanonicalCoordinatesAndInvariantsMatchTheClosedForms) {
  ASSERT_TRUE(a().canonical.defined) << a().canonical.reason;
  const double V = a().vehicle.params.V;
  MatrixXd Tc = MatrixXd::Zero(4, 4);
  Tc << 1, 0, 0, 0, 0, -V, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1;  // eq. 9
  EXPECT_EQ(a().canonical.T, Tc);

  // z'' = a11 w + (a12 - V) q, theta'' = a21 w + a22 q with w = z' + V theta.
  const Matrix2& m = a().vehicle.linear.a;
  const double expected[8] = {0.0, -m(0, 0), -m(0, 0) * V, V - m(0, 1), 0.0, -m(1, 0), -m(1, 0) * V, -m(1, 1)};
  const int keys[8] = {110, 111, 120, 121, 210, 211, 220, 221};
  ASSERT_EQ(a().invariants.size(), 8u);
  for (std::size_t n = 0; n < 8; ++n) {
    const auto& inv = a().invariants[n];
    EXPECT_EQ(inv.i * 100 + inv.j * 10 + inv.k, keys[n]);
    EXPECT_NEAR(inv.value, expected[n], 1e-9 * (1.0 + std::abs(expected[n]))) << keys[n];
  }
}

TEST_F(DefaultVehicle, ClosedLoopEigenvaluesAreThePaperPoles) {
  ASSERT_TRUE(a().closed_loop) << a().linearisation.reason;
  const auto& ev = a().closed_loop_eigenvalues;
  ASSERT_EQ(ev.size(), 4u);
  const double expected[4] = {-300.0, -300.0, -200.0, -200.0};
  for (std::size_t i = 0; i < 4; ++i) {
    // Double roots: determined to about sqrt(rounding) relative.
    EXPECT_NEAR(ev[i].real(), expected[i], 1e-3);
    EXPECT_NEAR(ev[i].imag(), 0.0, 1e-3);
  }
  MatrixXd eq36 = MatrixXd::Zero(4, 4);
  eq36 << 0, 1, 0, 0, -40000, -400, 0, 0, 0, 0, 0, 1, 0, 0, -90000, -600;
  EXPECT_LT((*a().closed_loop - eq36).norm(), 1e-6 * eq36.norm());
}

TEST_F(DefaultVehicle, DiscreteSystemIsEq25WithUnitBetas) {
  ASSERT_TRUE(a().discrete);
  const DiscreteSystem& d = *a().discrete;
  const double T = a().vehicle.delay;
  EXPECT_DOUBLE_EQ(d.T, T);
  MatrixXd Ad(5, 5), Bd(5, 2), Cd(1, 5);
  Ad << 1, T, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, T, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0;
  Bd << 0, 0, T, 0, 0, 0, 0, T, 0, 0;
  Cd << 1, 0, a().vehicle.params.L, 0, -1;
  EXPECT_LT((d.A - Ad).norm(), 1e-12);
  EXPECT_LT((d.B - Bd).norm(), 1e-12);
  EXPECT_LT((d.C - Cd).norm(), 1e-12);
}

TEST_F(DefaultVehicle, ZeroDynamicsHaveThePaperStructure) {
  // Hand-worked from eq. 26 with beta = I: eta = (z, theta, -T q) for input 1 and
  // (z, theta, T z') for input 2 give these P, Q, R (eq. 30).
  const double T = a().vehicle.delay, L = a().vehicle.params.L;
  MatrixXd P1(3, 3), R1(3, 2), Q1(3, 1), P2(3, 3), R2(3, 2), Q2(3, 1);
  P1 << 1, -L, L, 0, 1, -1, 0, 0, 1;
  R1 << 0, 1, 0, 0, 0, 0;
  Q1 << 0, 0, -T * T;
  P2 << 1, 0, 1, 0, 0, -1 / L, 0, 0, 1;
  R2 << 0, 0, 0, 1 / L, 0, 0;
  Q2 << 0, 0, T * T;
  const MatrixXd P[2] = {P1, P2}, R[2] = {R1, R2}, Q[2] = {Q1, Q2};
  ASSERT_EQ(a().zero_dynamics.size(), 2u);
  for (int input = 0; input < 2; ++input) {
    const InputZeroDynamics& z = a().zero_dynamics[static_cast<std::size_t>(input)];
    ASSERT_TRUE(z.decomposition.defined) << z.decomposition.reason;
    EXPECT_EQ(z.decomposition.relative_degree, 2);
    EXPECT_EQ(z.decomposition.V_star.cols(), 3);
    EXPECT_LT((z.decomposition.P - P[input]).norm(), 1e-12) << "input " << input + 1 << "\n" << z.decomposition.P;
    EXPECT_LT((z.decomposition.R - R[input]).norm(), 1e-12) << "input " << input + 1 << "\n" << z.decomposition.R;
    EXPECT_LT((z.decomposition.Q - Q[input]).norm(), 1e-15) << "input " << input + 1 << "\n" << z.decomposition.Q;
    ASSERT_TRUE(z.verdict);
    EXPECT_TRUE(z.verdict->pq_controllable);
    EXPECT_TRUE(z.verdict->holds);
  }
}

TEST_F(DefaultVehicle, GeneralBasisAgreesOnTheBasisIndependentProperties) {
  const DiscreteSystem& d = *a().discrete;
  for (int input = 0; input < 2; ++input) {
    const MatrixXd eta = zero_dynamics_rows(d.A, d.B, d.C.row(0), input, default_rank_tolerance);
    const ZeroDynamics general = zero_dynamics(d.A, d.B, d.C.row(0), input, eta, default_rank_tolerance);
    ASSERT_TRUE(general.defined) << general.reason;
    const ZeroDynamics& paper = a().zero_dynamics[static_cast<std::size_t>(input)].decomposition;
    const auto general_spectrum = sorted_eigenvalues(general.P);
    const auto paper_spectrum = sorted_eigenvalues(paper.P);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(general_spectrum[i] - paper_spectrum[i]), 0.0, 1e-6);
    EXPECT_EQ(proposition1(general.P, general.Q, general.R, default_rank_tolerance).pq_controllable, true);
    // The unit-row rule also keeps the printed shape: P upper triangular, Q = [0, 0, q].
    EXPECT_LT(std::abs(general.P(1, 0)) + std::abs(general.P(2, 0)) + std::abs(general.P(2, 1)), 1e-12);
    EXPECT_LT(std::abs(general.Q(0, 0)) + std::abs(general.Q(1, 0)), 1e-15);
  }
}

TEST_F(DefaultVehicle, EveryClaimHolds) {
  EXPECT_EQ(a().claims.size(), 10u + 1u + 2u * 7u);
  for (const Claim& c : a().claims) {
    EXPECT_EQ(c.status, ClaimStatus::holds) << c.id << ": " << c.statement << " -- " << c.detail;
  }
}

TEST_F(DefaultVehicle, JsonHasTheDocumentedKeysAndShapes) {
  const nlohmann::ordered_json j = to_json(a());
  for (const char* key : {"A", "B", "open_loop_eigenvalues", "closed_loop_eigenvalues", "kalman_rank",
                          "relative_degree", "decoupling_matrix", "Tc", "Ac", "Bc", "alpha", "closed_loop_matrix",
                          "discrete", "claims", "undefined"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  expect_shape(j["A"], 4, 4, "A");
  expect_shape(j["B"], 4, 2, "B");
  expect_shape(j["Tc"], 4, 4, "Tc");
  expect_shape(j["closed_loop_eigenvalues"], 4, 2, "closed_loop_eigenvalues");
  expect_shape(j["open_loop_eigenvalues"], 4, 2, "open_loop_eigenvalues");
  EXPECT_EQ(j["kalman_rank"], 4);
  for (const char* mode : {"free", "bottom_planing", "top_planing"}) {
    EXPECT_EQ(j["relative_degree"][mode], nlohmann::ordered_json::array({2, 2})) << mode;
  }
  std::vector<std::string> alpha_keys;
  for (const auto& [key, value] : j["alpha"].items()) alpha_keys.push_back(key);
  EXPECT_EQ(alpha_keys, (std::vector<std::string>{"110", "111", "120", "121", "210", "211", "220", "221"}));
  const auto& d = j["discrete"];
  EXPECT_DOUBLE_EQ(d["T"].get<double>(), 0.024);
  expect_shape(d["Ad"], 5, 5, "Ad");
  expect_shape(d["Bd"], 5, 2, "Bd");
  expect_shape(d["Cd"], 1, 5, "Cd");
  ASSERT_EQ(d["zero_dynamics"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& z = d["zero_dynamics"][i];
    EXPECT_EQ(z["input"], i + 1);
    EXPECT_EQ(z["relative_degree"], 2);
    expect_shape(z["Tcd"], 5, 5, "Tcd");
    expect_shape(z["P"], 3, 3, "P");
    expect_shape(z["Q"], 3, 1, "Q");
    expect_shape(z["R"], 3, 2, "R");
    EXPECT_EQ(z["pq_controllable"], true);
    EXPECT_EQ(z["proposition1"]["holds"], true);
  }
  EXPECT_TRUE(j["undefined"].empty());
  expect_all_finite(j, "");
  EXPECT_EQ(analysis_json(paper_scenario()).dump(), j.dump());
}

TEST_F(DefaultVehicle, TypedTreeKeepsEveryArrayBitForBit) {
  const nlohmann::ordered_json typed = to_typed_json(a());
  ASSERT_TRUE(typed["A"].is_binary());
  const auto A = std::get<Eigen::MatrixXd>(array_of(typed["A"].get_binary()));
  EXPECT_EQ(A.rows(), 4);
  EXPECT_EQ(A.cols(), 4);
  EXPECT_TRUE((A.array() == a().A.array()).all());
  const auto B = std::get<Eigen::MatrixXd>(array_of(typed["B"].get_binary()));
  EXPECT_TRUE((B.array() == a().B.array()).all());  // 4 x 2: rows and columns not swapped
  const auto eigenvalues =
      std::get<std::vector<std::complex<double>>>(array_of(typed["open_loop_eigenvalues"].get_binary()));
  EXPECT_EQ(eigenvalues, a().open_loop_eigenvalues);
  // The plain spelling is what --json prints: rows of the matrix, [re, im] pairs.
  const nlohmann::ordered_json plain = plain_json(typed);
  EXPECT_EQ(plain, to_json(a()));
  EXPECT_EQ(plain["B"][3][1].get<double>(), a().B(3, 1));
  EXPECT_EQ(plain["open_loop_eigenvalues"][0][1].get<double>(), a().open_loop_eigenvalues[0].imag());
  EXPECT_THROW(array_of(nlohmann::ordered_json::binary({1, 2, 3}, 1).get_binary()), std::invalid_argument);
  EXPECT_THROW(array_of(nlohmann::ordered_json::binary({1, 2, 3}).get_binary()), std::invalid_argument);
}

TEST_F(DefaultVehicle, ReportHasOneLinePerClaim) {
  const std::string report = format_report(a());
  EXPECT_NE(report.find("Claims of the paper"), std::string::npos);
  EXPECT_EQ(report.find("does not hold"), std::string::npos);
  std::size_t lines = 0;
  for (std::size_t pos = report.find("\n  holds "); pos != std::string::npos; pos = report.find("\n  holds ", pos + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, a().claims.size());
}

// ---------------------------------------------------------------------------

TEST(Analysis, SampleTimeComesFromDiscreteT) {
  const VehicleAnalysis a = analyze(scenario_with({{"discrete.T", "0.01"}}));
  ASSERT_TRUE(a.discrete);
  EXPECT_DOUBLE_EQ(a.discrete->T, 0.01);
  EXPECT_NEAR(a.zero_dynamics[0].decomposition.Q(2, 0), -1e-4, 1e-15);
  EXPECT_NE(format_report(a).find("not z(t - tau)"), std::string::npos);
}

TEST(Analysis, GainsMoveTheClosedLoopPoles) {
  // s^2 + 100 s + 2500 = (s + 50)^2 and s^2 + 2 s + 5 = (s + 1)^2 + 4.
  const VehicleAnalysis a = analyze(scenario_with({{"controller.gains.k110", "2500"},
                                                   {"controller.gains.k111", "100"},
                                                   {"controller.gains.k220", "5"},
                                                   {"controller.gains.k221", "2"}}));
  const auto& ev = a.closed_loop_eigenvalues;
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_NEAR(ev[0].real(), -50.0, 1e-4);
  EXPECT_NEAR(ev[1].real(), -50.0, 1e-4);
  EXPECT_NEAR(ev[2].real(), -1.0, 1e-9);
  EXPECT_NEAR(std::abs(ev[2].imag()), 2.0, 1e-9);
  EXPECT_EQ(claim(a, "closed_loop").status, ClaimStatus::holds) << claim(a, "closed_loop").detail;
}

TEST(Analysis, SaysWhatItsLinearLoopsLeaveOut) {
  EXPECT_TRUE(analyze(scenario_with({})).loop_caveats.empty());
  const VehicleAnalysis a = analyze(scenario_with({{"controller.type", "receding_horizon"},
                                                   {"actuator.max_deflection", "0.7"},
                                                   {"actuator.cavitator.max_rate", "50"}}));
  ASSERT_EQ(a.loop_caveats.size(), 3u);
  EXPECT_EQ(a.loop_caveats[0], "the scenario flies controller.type = \"receding_horizon\"; these loops are the paper's "
                               "feedback-linearising law's with the scenario's gains");
  EXPECT_EQ(a.loop_caveats[1], "the fin limits (+-0.7 rad) are left out: the results hold only while no limit is active");
  EXPECT_EQ(a.loop_caveats[2], "the cavitator limits (+-0.7 rad, +-50 rad/s) are left out: the results hold only "
                               "while no limit is active");
  EXPECT_NE(format_report(a).find("  note (7 and 8): the fin limits (+-0.7 rad)"), std::string::npos);
  EXPECT_EQ(to_json(a)["loop_caveats"].size(), 3u);
}

TEST(Analysis, AnotherVehicleKeepsTheConclusions) {
  const VehicleAnalysis a =
      analyze(scenario_with({{"vehicle.V", "50"}, {"vehicle.L", "1.5"}, {"vehicle.m", "1.5"}}));
  ASSERT_TRUE(a.discrete);
  EXPECT_DOUBLE_EQ(a.discrete->T, 1.5 / 50.0);
  for (const Claim& c : a.claims) EXPECT_EQ(c.status, ClaimStatus::holds) << c.id << ": " << c.detail;
}

TEST(Analysis, SingularDecouplingMatrixIsReportedAsUndefined) {
  // Fins with no effect: CAB loses rank, so nothing after the inversion exists.
  const VehicleAnalysis a = analyze(scenario_with({{"vehicle.n", "1e-12"}}));
  EXPECT_FALSE(a.relative_degree.defined);
  EXPECT_FALSE(a.linearisation.defined);
  EXPECT_FALSE(a.closed_loop);
  EXPECT_FALSE(a.discrete);
  EXPECT_EQ(claim(a, "decoupling_invertible").status, ClaimStatus::fails);
  EXPECT_EQ(claim(a, "closed_loop").status, ClaimStatus::undefined);
  EXPECT_NE(claim(a, "closed_loop").detail.find("singular"), std::string::npos);
  EXPECT_EQ(claim(a, "discrete_form").status, ClaimStatus::undefined);

  const nlohmann::ordered_json j = to_json(a);
  EXPECT_TRUE(j["closed_loop_matrix"].is_null());
  EXPECT_TRUE(j["closed_loop_eigenvalues"].is_null());
  EXPECT_TRUE(j["discrete"].is_null());
  EXPECT_TRUE(j["undefined"].contains("closed_loop_matrix"));
  EXPECT_TRUE(j["undefined"].contains("discrete"));
  expect_all_finite(j, "");
  EXPECT_NE(format_report(a).find("undefined: "), std::string::npos);
}

TEST(Analysis, APlaningLoopWhoseRootsDoNotConvergeIsReportedAsUndefined) {
  // An actuator ten orders faster than the paper's: valid, but beyond the root finder.
  const VehicleAnalysis a = analyze(scenario_with({{"actuator.bandwidth", "1e12"}}), {.planing_chart = false});
  EXPECT_FALSE(a.planing_loop);
  EXPECT_NE(a.planing_loop_reason.find("no characteristic root of the planing loop converged"), std::string::npos);
  const nlohmann::ordered_json j = to_json(a);
  expect_all_finite(j, "");
  EXPECT_NE(format_report(a).find("undefined: no characteristic root"), std::string::npos);
}

TEST(Analysis, BadScenarioIsAnInputError) {
  EXPECT_THROW(scenario_with({{"discrete.T", "0"}}), InputError);
}

// ---------------------------------------------------------------------------

TEST(RelativeDegreeAt, AgreesWithTheLinearAlgorithmOnALinearField) {
  MatrixXd A(3, 3), B(3, 1), C(1, 3);
  A << 0, 1, 0, 0, 0, 1, -2, -3, -4;
  B << 0, 0, 5;
  C << 1, 0, 0;
  const VectorField f = [&](const VectorXd& x) -> VectorXd { return A * x; };
  const RelativeDegree nonlinear = relative_degree_at(f, B, C, Eigen::Vector3d(0.3, -0.2, 0.1), 1e-6);
  const RelativeDegree linear = relative_degree(A, B, C, default_rank_tolerance);
  ASSERT_TRUE(nonlinear.orders[0]);
  EXPECT_EQ(*nonlinear.orders[0], 3);
  EXPECT_EQ(nonlinear.orders, linear.orders);
  EXPECT_NEAR(nonlinear.decoupling(0, 0), linear.decoupling(0, 0), 1e-5);
}

TEST(RelativeDegreeAt, DependsOnThePointForANonlinearField) {
  // x1' = sin(x2), x2' = x3, x3' = u: L_g L_f^2 x1 = cos(x2).
  const VectorField f = [](const VectorXd& x) -> VectorXd { return Eigen::Vector3d(std::sin(x(1)), x(2), 0.0); };
  const MatrixXd G = Eigen::Vector3d(0.0, 0.0, 1.0);
  const MatrixXd C = Eigen::RowVector3d(1.0, 0.0, 0.0);
  const RelativeDegree at = relative_degree_at(f, G, C, Eigen::Vector3d(0.1, 0.3, 0.7), 1e-6);
  ASSERT_TRUE(at.orders[0]);
  EXPECT_EQ(*at.orders[0], 3);
  EXPECT_NEAR(at.decoupling(0, 0), std::cos(0.3), 1e-5);

  // x1' = x2^2, x2' = u: L_g L_f x1 = 2 x2 vanishes at x2 = 0, and so does every
  // higher product there, so no relative degree exists at that point.
  const VectorField g = [](const VectorXd& x) -> VectorXd { return Eigen::Vector2d(x(1) * x(1), 0.0); };
  const MatrixXd G2 = Eigen::Vector2d(0.0, 1.0);
  const MatrixXd C2 = Eigen::RowVector2d(1.0, 0.0);
  const RelativeDegree regular = relative_degree_at(g, G2, C2, Eigen::Vector2d(0.0, 1.0), 1e-6);
  ASSERT_TRUE(regular.orders[0]);
  EXPECT_EQ(*regular.orders[0], 2);
  EXPECT_NEAR(regular.decoupling(0, 0), 2.0, 1e-6);
  const RelativeDegree singular = relative_degree_at(g, G2, C2, Eigen::Vector2d(0.0, 0.0), 1e-6);
  EXPECT_FALSE(singular.orders[0]);
  EXPECT_FALSE(singular.defined);
}

TEST(TrackingPoles, AreTheRootsOfBothQuadratics) {
  TrackingGains gains;
  gains.k110 = 5.0;
  gains.k111 = 2.0;
  gains.k220 = 6.0;
  gains.k221 = 5.0;
  const auto poles = tracking_poles(gains);
  ASSERT_EQ(poles.size(), 4u);
  EXPECT_NEAR(poles[0].real(), -3.0, 1e-12);
  EXPECT_NEAR(poles[1].real(), -2.0, 1e-12);
  EXPECT_NEAR(poles[2].real(), -1.0, 1e-12);
  EXPECT_NEAR(poles[2].imag(), -2.0, 1e-12);
  EXPECT_NEAR(poles[3].imag(), 2.0, 1e-12);
}

TEST(TrackingLoopPoles, KeepDepthAndPitchApart) {
  TrackingGains gains;
  gains.k110 = 5.0;  // s^2 + 2 s + 5 = (s + 1 - 2i)(s + 1 + 2i)
  gains.k111 = 2.0;
  gains.k220 = 6.0;  // s^2 + 5 s + 6 = (s + 3)(s + 2)
  gains.k221 = 5.0;
  const TrackingLoopPoles poles = tracking_loop_poles(gains);
  EXPECT_NEAR(std::abs(poles.depth[0] - std::complex<double>(-1.0, -2.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(poles.depth[1] - std::complex<double>(-1.0, 2.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(poles.pitch[0] - std::complex<double>(-3.0, 0.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(poles.pitch[1] - std::complex<double>(-2.0, 0.0)), 0.0, 1e-12);
}

TEST(PaperEtaRows, AreEq26ForAGeneralBeta) {
  DiscreteSystem d;
  d.A = MatrixXd::Identity(5, 5);
  d.B = MatrixXd::Zero(5, 2);
  const double T = 0.1, beta21 = 2.0, beta22 = 3.0, beta41 = 5.0, beta42 = 7.0;
  d.B(1, 0) = beta21 * T;
  d.B(1, 1) = beta22 * T;
  d.B(3, 0) = beta41 * T;
  d.B(3, 1) = beta42 * T;
  MatrixXd expected(3, 5);
  expected << 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, beta41 * T, 0, -beta21 * T, 0;
  EXPECT_LT((paper_eta_rows(d, 0) - expected).norm(), 1e-15);
  EXPECT_LT((paper_eta_rows(d, 0) * d.B.col(0)).norm(), 1e-15);
}

}  // namespace
