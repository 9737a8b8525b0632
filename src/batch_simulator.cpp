#include "supercav/batch_simulator.hpp"

#include "supercav/closed_loop.hpp"

#include "batch_internal.hpp"
#include "lane_kernel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <memory>
#include <stdexcept>

namespace supercav {

namespace {

using detail::LaneDoubles;
using detail::LaneKernel;

#if SUPERCAV_WIDE_LANES && defined(__AVX__)
#error "the wide lanes need a baseline without AVX (src/CMakeLists.txt); reconfigure the build from scratch"
#endif

std::unique_ptr<LaneKernel> make_baseline_kernel(const detail::LaneKernelSetup& setup) {
  return std::make_unique<detail::BatchLaneKernel<Batch>>(setup);
}

// Everything the engine knows of an instruction set, in one place.
struct LaneSet {
  InstructionSet set;
  std::string_view name;
  std::size_t lanes;
  bool (*available)();  // whether this processor (and its system) can run it
  std::unique_ptr<LaneKernel> (*make)(const detail::LaneKernelSetup&);
};

// Narrowest first. __builtin_cpu_supports also asks whether the system saves
// the wider registers; the AVX-512 file is compiled with FMA as well.
constexpr LaneSet lane_sets[] = {
    {InstructionSet::baseline, "baseline", Batch::size, [] { return true; }, make_baseline_kernel},
#if SUPERCAV_WIDE_LANES
    {InstructionSet::avx2, "avx2", 4, [] { return __builtin_cpu_supports("avx2") != 0; }, detail::make_avx2_kernel},
    {InstructionSet::avx512, "avx512", 8,
     [] { return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("fma") != 0; },
     detail::make_avx512_kernel},
#endif
};

// The entry of `set`; std::invalid_argument for a set this build does not have.
const LaneSet& lane_set(InstructionSet set) {
  for (const LaneSet& entry : lane_sets) {
    if (entry.set == set) return entry;
  }
  throw std::invalid_argument(fmt::format("simulate_batch: instruction set {} is not built into this library",
                                          static_cast<int>(set)));
}

template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> lane_of(const std::array<LaneDoubles, N>& v, std::size_t i) {
  Eigen::Matrix<double, static_cast<int>(N), 1> out;
  for (std::size_t k = 0; k < N; ++k) out[static_cast<int>(k)] = v[k][i];
  return out;
}

// One group of up to batch_lanes(set) runs: the loop of Simulator::step with the
// kernel's batch arithmetic and running totals, and per-lane noise, recorder events
// and stop rule. Lanes past the group's runs repeat its first run and are dropped.
class LaneGroup {
 public:
  LaneGroup(std::span<const Scenario> runs, InstructionSet set)
      : loop_(runs[0]),
        plant_(loop_.plant()),
        options_(runs[0].simulation),
        steps_per_sample_(loop_.simulator().steps_per_sample()),
        total_steps_(loop_.simulator().total_steps()),
        lanes_(batch_lanes(set)) {
    for (std::size_t i = 0; i < lanes_; ++i) {
      const Scenario& run = runs[i < runs.size() ? i : 0];
      nominal_gap_[i] = gap_of(run);
      noise_.emplace_back(run.noise, options_.dt);
      max_depth_error_[i] = run.simulation.max_depth_error;
      recorders_.emplace_back(plant_.vehicle().params, options_.validity, options_.decimate, total_steps_);
    }
    kernel_ = lane_set(set).make(
        {plant_, loop_.controller_setup(), nominal_gap_, options_.dt, options_.validity, max_depth_error_});
  }

  std::vector<SimulationResult> run(std::size_t count) {
    const double dt = options_.dt;
    const ReferenceTrack track(loop_.controller_setup().maneuver, plant_.vehicle().linear.V);
    const detail::LaneValues& v = kernel_->values();
    ReferencePose reference = track.pose_at(0.0);
    std::array<bool, detail::max_lanes> done{};
    std::array<double, detail::max_lanes> stop_time{};
    std::array<std::string, detail::max_lanes> stop_reason;
    std::size_t running = lanes_;
    const auto stop = [&](std::size_t i, double t, std::string reason) {
      done[i] = true;
      --running;
      stop_time[i] = t;
      stop_reason[i] = std::move(reason);
    };
    LaneDoubles gap{};
    for (std::size_t step = 0;; ++step) {
      const double t = static_cast<double>(step) * dt;
      for (std::size_t i = 0; i < lanes_; ++i) gap[i] = nominal_gap_[i] * (1.0 + noise_[i].advance());
      if (step % steps_per_sample_ == 0) kernel_->sample(t, track.at(t));
      const bool events = kernel_->first_stage(t, gap, reference);
      for (std::size_t i = 0; i < lanes_; ++i) {
        if (done[i] || !((events && v.events[i] != 0.0) || recorders_[i].records_row(step))) continue;
        const PlaningContact contact{static_cast<PlaningMode>(static_cast<int>(v.mode[i])), v.offset[i],
                                     v.immersion[i], v.angle[i], v.force[i]};
        recorders_[i].record_events(step, t, lane_of(v.state, i), lane_of(v.command, i), reference, contact, gap[i]);
      }
      if (step == total_steps_) {
        for (std::size_t i = 0; i < lanes_; ++i) {
          if (!done[i]) stop(i, t, {});
        }
        break;
      }
      const double t_next = static_cast<double>(step + 1) * dt;
      reference = track.pose_at(t_next);
      if (kernel_->finish_step(t, reference.z)) {
        for (std::size_t i = 0; i < lanes_; ++i) {
          if (v.diverging[i] != 0.0) {
            stop(i, t_next, divergence_reason(lane_of(v.state, i), reference.z, max_depth_error_[i]));
            kernel_->stop_lane(i);
          }
        }
      }
      if (running == 0) break;
    }
    kernel_->store_totals();
    for (std::size_t i = 0; i < lanes_; ++i) {
      RunningTotals<double> totals;
      std::size_t k = 0;
      totals.for_each([&](double& total) { total = v.totals[k++][i]; });
      recorders_[i].set_running_totals(totals);
      recorders_[i].finish(stop_time[i], std::move(stop_reason[i]));
    }
    std::vector<SimulationResult> results;
    for (std::size_t i = 0; i < count; ++i) {
      results.push_back(
          {recorders_[i].metrics(), recorders_[i].take_trajectory(), recorders_[i].take_planing_episodes()});
    }
    return results;
  }

 private:
  static double gap_of(const Scenario& s) { return make_vehicle(s.vehicle, s.transom_radius).cavity.nominal_gap; }

  ClosedLoop loop_;
  const Plant& plant_;
  SimulationOptions options_;
  std::size_t steps_per_sample_;
  std::size_t total_steps_;
  std::size_t lanes_;
  LaneDoubles nominal_gap_{};
  std::unique_ptr<LaneKernel> kernel_;
  std::vector<WallNoise> noise_;
  LaneDoubles max_depth_error_{};
  std::vector<Recorder> recorders_;
};

}  // namespace

namespace detail {
LaneKernel::~LaneKernel() = default;
}  // namespace detail

std::vector<InstructionSet> batch_instruction_sets() {
  std::vector<InstructionSet> sets;
  for (const LaneSet& entry : lane_sets) {
    if (entry.available()) sets.push_back(entry.set);
  }
  return sets;
}

InstructionSet widest_batch_instruction_set() {
  static const InstructionSet widest = batch_instruction_sets().back();
  return widest;
}

std::size_t batch_lanes(InstructionSet set) { return lane_set(set).lanes; }

std::string_view instruction_set_name(InstructionSet set) { return lane_set(set).name; }

bool batchable(const Scenario& scenario) { return scenario.controller.type == "feedback_linearizing"; }

std::string batch_shape(const Scenario& scenario) {
  Scenario shape = scenario;
  shape.noise = NoiseParams{};
  shape.transom_radius.reset();
  shape.simulation.max_depth_error = SimulationOptions{}.max_depth_error;
  return to_toml(shape);
}

bool one_batch_shape(std::span<const Scenario> scenarios) {
  if (scenarios.empty()) return true;
  const std::string shape = batch_shape(scenarios[0]);
  return std::all_of(scenarios.begin(), scenarios.end(),
                     [&](const Scenario& s) { return batchable(s) && batch_shape(s) == shape; });
}

std::vector<SimulationResult> detail::simulate_one_shape(std::span<const Scenario> scenarios, InstructionSet set) {
  assert(one_batch_shape(scenarios) && lane_set(set).available());
  std::vector<SimulationResult> results;
  results.reserve(scenarios.size());
  const std::size_t lanes = batch_lanes(set);
  for (std::size_t first = 0; first < scenarios.size(); first += lanes) {
    const std::span<const Scenario> group = scenarios.subspan(first, std::min(lanes, scenarios.size() - first));
    for (SimulationResult& r : LaneGroup(group, set).run(group.size())) results.push_back(std::move(r));
  }
  return results;
}

std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios, InstructionSet set) {
  if (scenarios.empty()) return {};
  if (!one_batch_shape(scenarios)) {
    throw std::invalid_argument("simulate_batch: the runs are not batchable runs of one shape");
  }
  if (!lane_set(set).available()) {
    throw std::invalid_argument(
        fmt::format("simulate_batch: this processor cannot run {}", instruction_set_name(set)));
  }
  return detail::simulate_one_shape(scenarios, set);
}

std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios) {
  return simulate_batch(scenarios, widest_batch_instruction_set());
}

}  // namespace supercav
