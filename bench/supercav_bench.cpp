// Speed of the closed-loop paper run and of one integration step.
// Run: build/bench/supercav_bench --benchmark_repetitions=5

#include "supercav/scenario.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/output.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace supercav;

// One whole 4 s paper run at dt = 1e-4 (40 000 RK4 steps), no file output.
void BM_PaperManeuver(benchmark::State& state) {
  ClosedLoop loop(paper_scenario());
  Simulator& simulator = loop.simulator();
  for (auto _ : state) {
    simulator.reset();
    while (simulator.step()) {
    }
    benchmark::DoNotOptimize(simulator.metrics().max_abs_z_error);
  }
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

}  // namespace

BENCHMARK_MAIN();
