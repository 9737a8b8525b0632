#include "supercav/sweep.hpp"

#include "supercav/batch_simulator.hpp"
#include "supercav/closed_loop.hpp"

#include "sweep_internal.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

// The pool: runs of a plan simulated on worker threads, rows in run order.

namespace supercav {

unsigned sweep_detail::thread_count(unsigned requested) {
  return requested ? requested : std::max(1u, std::thread::hardware_concurrency());
}

std::vector<SweepRow> run_batch(const SweepPlan& plan, std::size_t first, std::size_t count, unsigned threads) {
  std::vector<SweepRow> rows(count);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  // Workers claim consecutive runs that one call can fly: up to a batch's worth
  // of one batch shape, which advance together in the lanes of the batch engine
  // (simulate_batch equals simulate bit for bit), or a single run the lanes
  // cannot fly (the receding-horizon law's). A claim ends where the shape does,
  // so that such runs, and uneven ones (early divergence), spread over the
  // threads. Each row lands in its own slot.
  const std::size_t lanes = batch_lanes(widest_batch_instruction_set());
  const auto claim = [&]() -> std::pair<std::size_t, std::size_t> {
    std::size_t begin = next.load();
    for (;;) {
      if (begin >= count) return {count, count};
      std::size_t end = begin + 1;
      if (const Scenario head = sweep_run(plan, first + begin).scenario; batchable(head)) {
        const std::string shape = batch_shape(head);
        for (; end < std::min(count, begin + lanes); ++end) {
          const Scenario next_run = sweep_run(plan, first + end).scenario;
          if (!batchable(next_run) || batch_shape(next_run) != shape) break;
        }
      }
      if (next.compare_exchange_weak(begin, end)) return {begin, end};
    }
  };
  const auto simulate_group = [&](std::size_t begin, std::size_t end) {
    std::vector<SweepRun> runs;
    std::vector<Scenario> scenarios;
    for (std::size_t i = begin; i < end; ++i) {
      runs.push_back(sweep_run(plan, first + i));
      // Rows keep metrics only, which the simulator accumulates on every step
      // whatever the decimation; a sparse record saves allocating and faulting
      // in half a megabyte per run (a fifth of a run's time on a busy machine).
      runs.back().scenario.simulation.decimate = std::numeric_limits<int>::max();
      scenarios.push_back(runs.back().scenario);
    }
    std::vector<SimulationResult> results;
    if (scenarios.size() > 1) {
      results = simulate_batch(scenarios);
    } else {
      results.push_back(simulate(scenarios.front()));
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      rows[begin + k] = {runs[k].index, runs[k].seed, std::move(runs[k].parameters), results[k].metrics};
    }
  };
  const auto work = [&] {
    try {
      for (auto [begin, end] = claim(); begin < count; std::tie(begin, end) = claim()) simulate_group(begin, end);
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
