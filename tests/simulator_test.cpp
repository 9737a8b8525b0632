#include "supercav/simulator.hpp"

#include "supercav/closed_loop.hpp"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <new>

// Counts heap allocations while `counting` is set, to check the step loop: at
// glibc's allocation functions, which operator new (aligned or not) and Eigen's
// dynamic matrices all reach. The sanitizers own malloc, so their builds (and
// other C libraries) skip the count.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SUPERCAV_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SUPERCAV_SANITIZED 1
#endif
#if defined(__GLIBC__) && !defined(SUPERCAV_SANITIZED)
#define SUPERCAV_COUNTS_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

#ifdef SUPERCAV_COUNTS_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* malloc(std::size_t size) {
  if (counting) ++allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  if (counting) ++allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  if (counting) ++allocations;
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  if (counting) ++allocations;
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  void* p = memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace {

using namespace supercav;

Scenario noise_free_paper() {
  Scenario s = paper_scenario();
  s.noise.amplitude = 0.0;
  return s;
}

TEST(PaperRun, NoiseFreeRunTracksWithinAMillimetre) {
  const Metrics m = simulate(noise_free_paper()).metrics;
  EXPECT_FALSE(m.diverged);
  EXPECT_DOUBLE_EQ(m.simulated_time, 4.0);
  EXPECT_LT(m.max_abs_z_error, 1e-3);
}

TEST(PaperRun, PlanesOnBothWallsAsTheReferenceValuesSay) {
  // Expected from an independent account of the same model: immersion ~0.021 m,
  // planing ~28 % of the time, peak fin deflection ~0.63 rad.
  const Metrics m = simulate(noise_free_paper()).metrics;
  EXPECT_NEAR(m.max_immersion, 0.021, 0.002);
  EXPECT_NEAR(m.planing_fraction, 0.28, 0.02);
  EXPECT_NEAR(m.max_abs_delta_f, 0.63, 0.02);
  EXPECT_GT(m.top_planing_fraction, 0.05);  // the top mode is exercised
  EXPECT_LT(m.top_planing_fraction, m.planing_fraction);
  EXPECT_GE(m.planing_episodes, 2);
}

TEST(PaperRun, PlaningCompensationMattersWithExactKnowledge) {
  Scenario without = noise_free_paper();
  without.controller.planing_compensation = false;
  const Metrics with_comp = simulate(noise_free_paper()).metrics;
  const Metrics without_comp = simulate(without).metrics;
  EXPECT_GT(without_comp.max_abs_z_error, 3.0 * with_comp.max_abs_z_error);
  EXPECT_GT(without_comp.rms_z_error, 3.0 * with_comp.rms_z_error);
}

TEST(PaperRun, SeedReproducesANoisyRunBitForBit) {
  const Scenario s = paper_scenario();
  ASSERT_GT(s.noise.amplitude, 0.0);
  const SimulationResult a = simulate(s), b = simulate(s);
  EXPECT_EQ(a.trajectory.columns, b.trajectory.columns);
  EXPECT_EQ(a.metrics.max_abs_z_error, b.metrics.max_abs_z_error);
  Scenario other = s;
  other.noise.seed = 2;
  EXPECT_NE(simulate(other).trajectory.columns, a.trajectory.columns);
}

TEST(PaperRun, WallNoiseShowsInTheGapColumn) {
  const SimulationResult r = simulate(paper_scenario());
  const auto& gap = r.trajectory.columns[14];
  const double nominal = cavity_geometry(VehicleParams{}).nominal_gap;
  double lo = gap[0], hi = gap[0];
  for (double g : gap) lo = std::min(lo, g), hi = std::max(hi, g);
  EXPECT_LT(lo, 0.97 * nominal);
  EXPECT_GT(hi, 1.03 * nominal);
  EXPECT_GE(lo, 0.9 * nominal - 1e-15);
  EXPECT_LE(hi, 1.1 * nominal + 1e-15);
}

TEST(Simulator, SlowActuatorsDivergeAsAResult) {
  Scenario s = noise_free_paper();
  s.actuator.bandwidth = 20.0;
  const Metrics m = simulate(s).metrics;
  EXPECT_TRUE(m.diverged);
  EXPECT_GT(m.diverged_at, 0.0);
  EXPECT_LT(m.diverged_at, 4.0);
  EXPECT_DOUBLE_EQ(m.simulated_time, m.diverged_at);
}

TEST(Simulator, TheDepthErrorRuleIsConfigurableAndSaysWhy) {
  Scenario s = noise_free_paper();
  s.actuator.bandwidth = 20.0;
  const Metrics strict = simulate(s).metrics;
  s.simulation.max_depth_error = 0.01;
  const Metrics stricter = simulate(s).metrics;
  ASSERT_TRUE(strict.diverged && stricter.diverged);
  EXPECT_LT(stricter.diverged_at, strict.diverged_at);
  EXPECT_NE(stricter.stop_reason.find("simulation.max_depth_error = 0.01 m"), std::string::npos)
      << stricter.stop_reason;
  EXPECT_TRUE(simulate(noise_free_paper()).metrics.stop_reason.empty());
}

TEST(Simulator, AStopReasonReadsApartFromItsLimit) {
  Plant::State y = Plant::State::Zero();
  y[1] = 1.0004;
  EXPECT_EQ(divergence_reason(y, 0.0, 5.0), "|theta| = 1.0004 rad exceeds 1 rad");
  y[1] = 0.0;
  y[0] = 5.00002;
  EXPECT_EQ(divergence_reason(y, 0.0, 5.0), "|z - z_ref| = 5.00002 m exceeds simulation.max_depth_error = 5 m");
  EXPECT_EQ(divergence_reason(y, 0.0, 6.0), "");
}

TEST(Simulator, RateAndDeflectionLimitsHoldAtEveryStep) {
  Scenario s = noise_free_paper();
  s.simulation.duration = 1.0;
  s.actuator.max_deflection = 0.3;
  s.actuator.max_rate = 5.0;
  const SimulationResult r = simulate(s);
  EXPECT_LE(r.metrics.max_abs_delta_f_rate, 5.0);
  EXPECT_LE(r.metrics.max_abs_delta_c_rate, 5.0);
  EXPECT_LE(r.metrics.max_abs_delta_f, 0.3);
  EXPECT_GT(r.metrics.clamped_fraction, 0.0);  // the paper's controller asks for more
  EXPECT_LE(r.metrics.clamped_fraction, 1.0);
  const Metrics free = simulate(noise_free_paper()).metrics;
  EXPECT_EQ(free.clamped_fraction, 0.0);
  EXPECT_GT(free.max_abs_delta_f_rate, 5.0);
}

TEST(Simulator, PerChannelSettingsOverrideTheSharedOnes) {
  Scenario s = noise_free_paper();
  s.simulation.duration = 1.0;
  s.actuator.max_rate = 8.0;
  s.actuator.cavitator.max_rate = 2.0;
  const Metrics m = simulate(s).metrics;
  EXPECT_LE(m.max_abs_delta_c_rate, 2.0);
  EXPECT_GT(m.max_abs_delta_f_rate, 2.0);
  EXPECT_LE(m.max_abs_delta_f_rate, 8.0);
}

// Fails from sample `first_failure` on (0: the first), as an optimisation-based controller may.
class FailingController final : public Controller {
 public:
  explicit FailingController(int first_failure) : first_failure_(first_failure) {}
  Deflection compute(double, const Measurement& measured, const ReferencePoint&) override {
    if (calls_++ >= first_failure_) throw ControllerFailure("no feasible plan");
    return measured.delta;
  }
  void reset() override { calls_ = 0; }

 private:
  int first_failure_;
  int calls_ = 0;
};

SimulationResult run_failing_at_sample(int first_failure) {
  Scenario s = noise_free_paper();
  s.controller.sample_time = 1e-3;
  s.simulation.decimate = 1;
  ClosedLoop loop(s, [&](const ControllerSetup&) { return std::make_unique<FailingController>(first_failure); });
  return loop.simulator().run();
}

TEST(Simulator, AControllerFailureEndsTheRunAsAResult) {
  const SimulationResult result = run_failing_at_sample(2);
  EXPECT_TRUE(result.metrics.diverged);
  EXPECT_DOUBLE_EQ(result.metrics.diverged_at, 2e-3);
  EXPECT_EQ(result.metrics.stop_reason, "controller: no feasible plan");
  // The step start whose sample failed is recorded, with the command held from before.
  const Trajectory& tr = result.trajectory;
  ASSERT_EQ(tr.rows(), 21u);
  EXPECT_DOUBLE_EQ(tr.columns[0].back(), 2e-3);
  EXPECT_EQ(tr.columns[7].back(), tr.columns[7][19]);
}

TEST(Simulator, AControllerThatFailsAtOnceLeavesTheInitialState) {
  const SimulationResult result = run_failing_at_sample(0);
  EXPECT_TRUE(result.metrics.diverged);
  EXPECT_EQ(result.metrics.diverged_at, 0.0);
  ASSERT_EQ(result.trajectory.rows(), 1u);
  EXPECT_EQ(result.trajectory.columns[0][0], 0.0);
  EXPECT_EQ(result.trajectory.columns[1][0], 0.0);  // z at rest
}

TEST(Simulator, RecordIsDecimatedAndEndsAtTheFinalTime) {
  Scenario s = noise_free_paper();
  s.simulation.duration = 0.1;
  s.simulation.decimate = 7;  // 1000 steps: rows 0, 7, ..., 994 and the last
  const Trajectory tr = simulate(s).trajectory;
  EXPECT_EQ(tr.rows(), 1000u / 7u + 2u);
  EXPECT_DOUBLE_EQ(tr.columns[0][1], 7e-4);
  EXPECT_NEAR(tr.columns[0].back(), 0.1, 1e-12);
}

TEST(Simulator, ControllerHoldsItsCommandBetweenSamples) {
  Scenario s = noise_free_paper();
  s.simulation.duration = 0.5;
  s.simulation.decimate = 1;
  s.controller.sample_time = 1e-3;  // 10 steps
  const Trajectory tr = simulate(s).trajectory;
  const auto& cmd = tr.columns[7];
  for (std::size_t i = 3000; i < 3010; ++i) {
    if (i % 10) EXPECT_EQ(cmd[i], cmd[i - 1]) << i;
  }
  EXPECT_NE(cmd[3010], cmd[3009]);
}

// Final depth of a smooth run: no planing (a wide cavity), no noise, and a
// controller sample time that every dt divides, so each hold interval is smooth.
double smooth_final_depth(double dt) {
  Scenario s = noise_free_paper();
  s.transom_radius = 1.0;
  s.controller.sample_time = 1e-3;
  s.simulation.dt = dt;
  s.simulation.duration = 1.0;
  s.simulation.decimate = 1000000;
  const SimulationResult r = simulate(s);
  EXPECT_EQ(r.metrics.planing_fraction, 0.0);
  return r.trajectory.columns[1].back();
}

TEST(Simulator, RungeKuttaErrorFallsSixteenfoldWhenTheStepHalves) {
  const double z1 = smooth_final_depth(5e-4), z2 = smooth_final_depth(2.5e-4), z3 = smooth_final_depth(1.25e-4);
  const double ratio = (z1 - z2) / (z2 - z3);
  EXPECT_NEAR(ratio, 16.0, 2.0) << z1 << " " << z2 << " " << z3;
}

TEST(Simulator, DelayNeedNotBeAMultipleOfTheStep) {
  // tau = 1.8 / 73 s is not a multiple of dt; halving dt changes little.
  Scenario a = noise_free_paper();
  a.vehicle.V = 73.0;
  Scenario b = a;
  b.simulation.dt = 5e-5;
  b.simulation.decimate = 20;
  const SimulationResult ra = simulate(a), rb = simulate(b);
  ASSERT_FALSE(ra.metrics.diverged);
  EXPECT_GT(ra.metrics.planing_fraction, 0.1);
  EXPECT_NEAR(ra.metrics.max_immersion, rb.metrics.max_immersion, 1e-4);
  EXPECT_NEAR(ra.trajectory.columns[1].back(), rb.trajectory.columns[1].back(), 1e-5);
}

// Heap allocations of the steps of a run of `scenario`, after its reset().
long allocations_of_a_run(const Scenario& scenario) {
  ClosedLoop loop(scenario);
  Simulator& sim = loop.simulator();
  sim.reset();
  allocations = 0;
  counting = true;
  while (sim.step()) {
  }
  counting = false;
  EXPECT_FALSE(sim.metrics().diverged) << sim.metrics().stop_reason;
  return allocations.load();
}

TEST(Simulator, AllocationsAreCounted) {
#ifndef SUPERCAV_COUNTS_ALLOCATIONS
  GTEST_SKIP() << "allocations are counted only with glibc's allocator";
#endif
  allocations = 0;
  counting = true;
  const Eigen::VectorXd dynamic = Eigen::VectorXd::Ones(21);  // Eigen's own allocation, not operator new
  ::operator delete(::operator new(8));
  ::operator delete(::operator new(8, std::align_val_t{64}), std::align_val_t{64});
  counting = false;
  EXPECT_EQ(dynamic.sum(), 21.0);
  EXPECT_EQ(allocations.load(), 3);
}

TEST(Simulator, StepLoopDoesNotAllocate) {
#ifndef SUPERCAV_COUNTS_ALLOCATIONS
  GTEST_SKIP() << "allocations are counted only with glibc's allocator";
#endif
  Scenario s = paper_scenario();
  ClosedLoop loop(s);
  EXPECT_EQ(loop.simulator().total_steps(), 40000u);
  EXPECT_EQ(allocations_of_a_run(s), 0);
}

TEST(Simulator, StepLoopOfTheRecedingHorizonLawDoesNotAllocate) {
#ifndef SUPERCAV_COUNTS_ALLOCATIONS
  GTEST_SKIP() << "allocations are counted only with glibc's allocator";
#endif
  Scenario s = paper_scenario();
  s.controller.type = "receding_horizon";
  s.actuator.max_deflection = 0.3;
  s.actuator.max_rate = 10.0;
  s.simulation.duration = 0.2;
  EXPECT_EQ(allocations_of_a_run(s), 0);
}

}  // namespace
