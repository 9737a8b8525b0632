#include "supercav/sweep.hpp"

#include "supercav/batch_simulator.hpp"
#include "supercav/closed_loop.hpp"

#include "batch_internal.hpp"
#include "sweep_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

// The pool: runs of a plan simulated on worker threads, rows in run order.

namespace supercav {

unsigned sweep_detail::thread_count(unsigned requested) {
  return requested ? requested : std::max(1u, std::thread::hardware_concurrency());
}

std::vector<SweepRow> run_batch(const SweepPlan& plan, std::size_t first, std::size_t count, unsigned threads) {
  // sweep_run wraps an index past the end around the grid, which would make up runs.
  if (const std::size_t total = run_count(plan); first > total || count > total - first) {
    throw std::out_of_range(
        fmt::format("run_batch: {} runs from run {} reach past the sweep's {} runs", count, first, total));
  }
  std::vector<SweepRow> rows(count);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  // Workers claim consecutive runs that one call can fly: up to a batch's worth
  // of one batch shape, which advance together in the lanes of the batch engine
  // (simulate_batch equals simulate bit for bit), or a single run the lanes
  // cannot fly (the receding-horizon law's). A claim ends where the shape does,
  // so that such runs, and uneven ones (early divergence), spread over the
  // threads. Each row lands in its own slot. A claim keeps the runs it built,
  // so that each run's scenario and shape are worked out once.
  const InstructionSet set = widest_batch_instruction_set();
  const std::size_t lanes = batch_lanes(set);
  struct Claim {
    std::size_t begin;
    std::vector<SweepRun> runs;
  };
  // Rows keep metrics only, which the simulator accumulates on every step
  // whatever the decimation; a sparse record saves allocating and faulting in
  // half a megabyte per run (a fifth of a run's time on a busy machine). Set
  // before shapes are compared, so that runs differing in decimation share lanes.
  const auto metrics_run = [&](std::size_t i) {
    SweepRun run = sweep_run(plan, first + i);
    run.scenario.simulation.decimate = std::numeric_limits<int>::max();
    return run;
  };
  const auto claim = [&]() -> Claim {
    std::size_t begin = next.load();
    for (;;) {
      if (begin >= count) return {count, {}};
      std::vector<SweepRun> runs;
      runs.push_back(metrics_run(begin));
      if (batchable(runs.front().scenario)) {
        const std::string shape = batch_shape(runs.front().scenario);
        for (std::size_t end = begin + 1; end < std::min(count, begin + lanes); ++end) {
          SweepRun run = metrics_run(end);
          if (!batchable(run.scenario) || batch_shape(run.scenario) != shape) break;
          runs.push_back(std::move(run));
        }
      }
      if (next.compare_exchange_weak(begin, begin + runs.size())) return {begin, std::move(runs)};
    }
  };
  const auto simulate_claim = [&](Claim claimed) {
    std::vector<Scenario> scenarios;
    scenarios.reserve(claimed.runs.size());
    for (SweepRun& run : claimed.runs) scenarios.push_back(std::move(run.scenario));
    std::vector<SimulationResult> results;
    if (scenarios.size() > 1) {
      results = detail::simulate_one_shape(scenarios, set);
    } else {
      results.push_back(simulate(scenarios.front()));
    }
    for (std::size_t k = 0; k < claimed.runs.size(); ++k) {
      SweepRun& run = claimed.runs[k];
      rows[claimed.begin + k] = {run.index, run.seed, std::move(run.parameters), results[k].metrics};
    }
  };
  const auto work = [&] {
    try {
      for (Claim claimed = claim(); claimed.begin < count; claimed = claim()) simulate_claim(std::move(claimed));
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      next = count;
    }
  };
  const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(sweep_detail::thread_count(threads), count));
  if (workers <= 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(workers);
    for (unsigned t = 0; t < workers; ++t) pool.emplace_back(work);
  }
  if (error) std::rethrow_exception(error);
  return rows;
}

}  // namespace supercav
