// Speed of sweeps: the 1000-run Monte Carlo of the paper scenario over wall-noise
// seeds (studies/monte_carlo.toml), simulated on 1 and 2 threads, and the whole
// `supercav sweep` path (chunks on disk, summary) on 2 threads.
// Run: build/bench/supercav_bench --benchmark_filter=MonteCarlo

#include "supercav/batch_simulator.hpp"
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

// One thread, simulate_batch over 40 of those runs in the lanes of each
// instruction set this processor has (0 baseline, 1 AVX2, 2 AVX-512).
void BM_MonteCarloLanes(benchmark::State& state) {
  const std::vector<InstructionSet> sets = batch_instruction_sets();
  const auto index = static_cast<std::size_t>(state.range(0));
  if (index >= sets.size()) {
    state.SkipWithError("this processor lacks the instruction set");
    return;
  }
  const SweepPlan plan = paper_monte_carlo();
  std::vector<Scenario> runs;
  for (std::size_t i = 0; i < 40; ++i) runs.push_back(sweep_run(plan, i).scenario);
  for (auto _ : state) benchmark::DoNotOptimize(simulate_batch(runs, sets[index]));
  state.SetLabel(std::string(instruction_set_name(sets[index])));
  state.counters["runs/s"] =
      benchmark::Counter(static_cast<double>(runs.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MonteCarloLanes)->DenseRange(0, 2)->ArgName("set")->Unit(benchmark::kMillisecond);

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
