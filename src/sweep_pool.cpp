#include "supercav/sweep.hpp"

#include "supercav/batch_simulator.hpp"
#include "supercav/closed_loop.hpp"

#include "sweep_internal.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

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
  // Workers pull one batch's worth of consecutive runs at a time, so uneven runs (early
  // divergence) do not leave a thread idle; runs of one batch shape among them
  // advance together in the lanes of the batch engine, the others one by one
  // (simulate_batch equals simulate bit for bit). Each row lands in its own slot.
  const std::size_t lanes = batch_lanes(widest_batch_instruction_set());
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
    const bool together = scenarios.size() > 1 && one_batch_shape(scenarios);
    std::vector<SimulationResult> results;
    if (together) {
      results = simulate_batch(scenarios);
    } else {
      for (const Scenario& s : scenarios) results.push_back(simulate(s));
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      rows[begin + k] = {runs[k].index, runs[k].seed, std::move(runs[k].parameters), results[k].metrics};
    }
  };
  const auto work = [&] {
    for (std::size_t i = next.fetch_add(lanes); i < count; i = next.fetch_add(lanes)) {
      try {
        simulate_group(i, std::min(count, i + lanes));
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(sweep_detail::thread_count(threads), (count + lanes - 1) / lanes));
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
