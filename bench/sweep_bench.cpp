// Speed of sweeps: the 1000-run Monte Carlo of the paper scenario over wall-noise
// seeds (studies/monte_carlo.toml), simulated on 1 and 2 threads, and the whole
// `supercav sweep` path (chunks on disk, summary) on 2 threads.
// Run: build/bench/supercav_bench --benchmark_filter=MonteCarlo

#include "supercav/sweep.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>

namespace {

using namespace supercav;

// The plan of studies/monte_carlo.toml, inline so the benchmark runs from any folder.
SweepPlan paper_monte_carlo() {
  return parse_sweep(R"(
[monte_carlo]
runs = 1000
seed = 1
"cavity.noise.seed" = "per-run"
)",
                     "monte_carlo.toml", ".");
}

// Simulation only: run_batch over all 1000 runs on state.range(0) threads.
void BM_MonteCarloBatch(benchmark::State& state) {
  const SweepPlan plan = paper_monte_carlo();
  const auto threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(run_batch(plan, 0, run_count(plan), threads));
  }
  state.counters["runs/s"] =
      benchmark::Counter(static_cast<double>(run_count(plan)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MonteCarloBatch)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The full sweep into a fresh folder: what `supercav sweep --jobs 2` does after parsing.
void BM_MonteCarloSweepToDisk(benchmark::State& state) {
  const SweepPlan plan = paper_monte_carlo();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("supercav_sweep_bench_{}", ::getpid());
  SweepOptions options;
  options.threads = 2;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    state.ResumeTiming();
    run_sweep(plan, dir, options);
  }
  std::filesystem::remove_all(dir);
  state.counters["runs/s"] =
      benchmark::Counter(static_cast<double>(run_count(plan)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MonteCarloSweepToDisk)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
