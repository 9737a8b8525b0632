// Speed of the closed-loop paper run, of one integration step and of the
// receding-horizon controller.
// Run: build/bench/supercav_bench --benchmark_repetitions=5

#include "supercav/scenario.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/output.hpp"
#include "supercav/controller_factory.hpp"
#include "supercav/noise.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>

namespace {

using namespace supercav;

// Whole runs of `scenario`, no file output.
void time_whole_runs(benchmark::State& state, const Scenario& scenario) {
  ClosedLoop loop(scenario);
  Simulator& simulator = loop.simulator();
  for (auto _ : state) {
    simulator.reset();
    while (simulator.step()) {
    }
    benchmark::DoNotOptimize(simulator.metrics().max_abs_z_error);
  }
}

// One whole 4 s paper run at dt = 1e-4 (40 000 RK4 steps).
void BM_PaperManeuver(benchmark::State& state) {
  time_whole_runs(state, paper_scenario());
  state.counters["steps/s"] = benchmark::Counter(40000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PaperManeuver)->Unit(benchmark::kMillisecond);

// One RK4 step of the paper run, including controller and record.
void BM_Step(benchmark::State& state) {
  ClosedLoop loop(paper_scenario());
  Simulator& simulator = loop.simulator();
  for (auto _ : state) {
    if (!simulator.step()) {
      state.PauseTiming();
      simulator.reset();
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_Step)->Unit(benchmark::kNanosecond);

// trajectory.csv of the paper run (4001 rows, about 1 MB) into memory.
void BM_TrajectoryCsv(benchmark::State& state) {
  const Trajectory trajectory = simulate(paper_scenario()).trajectory;
  for (auto _ : state) benchmark::DoNotOptimize(trajectory_csv(trajectory));
}
BENCHMARK(BM_TrajectoryCsv)->Unit(benchmark::kMillisecond);

// The wall noise of one paper run: one Ornstein-Uhlenbeck step over a polar
// normal draw at every step start, the last one's included (40 001).
void BM_WallNoise(benchmark::State& state) {
  const Scenario scenario = paper_scenario();
  const std::size_t draws = ClosedLoop(scenario).simulator().total_steps() + 1;
  for (auto _ : state) {
    WallNoise noise(scenario.noise, scenario.simulation.dt);
    double sum = 0.0;
    for (std::size_t k = 0; k < draws; ++k) sum += noise.advance();
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_WallNoise)->Unit(benchmark::kMicrosecond);

// The paper run flown by the receding-horizon controller with moderate limits
// (+-0.7 rad, 50 rad/s on both channels), as README.md measures it.
Scenario receding_horizon_paper() {
  Scenario s = paper_scenario();
  s.controller.type = "receding_horizon";
  s.actuator.max_deflection = 0.7;
  s.actuator.max_rate = 50.0;
  return s;
}

// One whole 4 s receding-horizon run (4000 QP solves).
void BM_RecedingHorizonManeuver(benchmark::State& state) { time_whole_runs(state, receding_horizon_paper()); }
BENCHMARK(BM_RecedingHorizonManeuver)->Unit(benchmark::kMillisecond);

// Adds up the time spent in the controller it wraps.
class TimedController final : public Controller {
 public:
  explicit TimedController(std::unique_ptr<Controller> inner) : inner_(std::move(inner)) {}
  Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) override {
    const auto start = std::chrono::steady_clock::now();
    const Deflection command = inner_->compute(t, measured, reference);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return command;
  }
  void reset() override { inner_->reset(); }
  double seconds = 0.0;

 private:
  std::unique_ptr<Controller> inner_;
};

// Controller time per control step of the receding-horizon run: one solve
// interval (1 ms, ten samples) of the closed loop, whose first sample builds and
// solves the QP; the plant's integration is not counted.
void BM_RecedingHorizonStep(benchmark::State& state) {
  TimedController* timed = nullptr;
  ClosedLoop loop(receding_horizon_paper(), [&timed](const ControllerSetup& setup) {
    auto controller = std::make_unique<TimedController>(make_controller(setup));
    timed = controller.get();
    return controller;
  });
  Simulator& simulator = loop.simulator();
  const int steps_per_solve = 10;  // solve_interval 1 ms / dt 0.1 ms
  for (auto _ : state) {
    timed->seconds = 0.0;
    for (int i = 0; i < steps_per_solve; ++i) {
      if (!simulator.step()) simulator.reset();
    }
    state.SetIterationTime(timed->seconds);
  }
}
BENCHMARK(BM_RecedingHorizonStep)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
