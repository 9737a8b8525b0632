#include "supercav/batch_simulator.hpp"

#include "supercav/closed_loop.hpp"
#include "supercav/feedback_linearizing_controller.hpp"
#include "supercav/integrator.hpp"

#include <array>
#include <stdexcept>

namespace supercav {

namespace {

constexpr std::size_t lanes = Batch::size;

template <int N>
Eigen::Matrix<double, N, 1> lane_of(const Eigen::Matrix<Batch, N, 1>& v, std::size_t i) {
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k) out[k] = v[k].get(i);
  return out;
}

Batch batch_of(const std::array<double, lanes>& values) { return Batch::load_unaligned(values.data()); }

template <class F>
Batch per_lane(F&& f) {
  std::array<double, lanes> values;
  for (std::size_t i = 0; i < lanes; ++i) values[i] = f(i);
  return batch_of(values);
}

// One group of up to `lanes` runs: the loop of Simulator::step with a Batch
// state, the paper's law for Batch, and per-lane recorders, noise and stop rule.
// Lanes past the group's runs repeat its first run and are dropped.
class LaneGroup {
 public:
  explicit LaneGroup(std::span<const Scenario> runs)
      : loop_(runs[0]),
        plant_(loop_.plant()),
        options_(runs[0].simulation),
        steps_per_sample_(loop_.simulator().steps_per_sample()),
        total_steps_(loop_.simulator().total_steps()),
        nominal_gap_(per_lane([&](std::size_t i) { return gap_of(runs[i < runs.size() ? i : 0]); })),
        law_(loop_.controller_setup(), nominal_gap_),
        memory_(options_.dt, plant_.vehicle().delay, Vec4<Batch>::Constant(Batch(0.0))) {
    for (std::size_t i = 0; i < lanes; ++i) {
      const Scenario& run = runs[i < runs.size() ? i : 0];
      noise_.emplace_back(run.noise, options_.dt);
      max_depth_error_[i] = run.simulation.max_depth_error;
      recorders_.emplace_back(plant_.vehicle().params, options_.validity, options_.decimate, total_steps_);
    }
  }

  std::vector<SimulationResult> run(std::size_t count) {
    const double dt = options_.dt, delay = plant_.vehicle().delay;
    const ReferenceTrack track(loop_.controller_setup().maneuver, plant_.vehicle().linear.V);
    const ActuatorParams& actuator = plant_.actuator();
    Vec6<Batch> y = plant_.initial_state().cast<Batch>();
    Vec2<Batch> command = y.tail<2>();
    ReferencePoint reference = track.at(0.0);
    std::array<bool, lanes> done{};
    std::size_t running = lanes;
    for (std::size_t step = 0;; ++step) {
      const double t = static_cast<double>(step) * dt;
      const Batch gap = nominal_gap_ * per_lane([&](std::size_t i) { return 1.0 + noise_[i].advance(); });
      if (step % steps_per_sample_ == 0) {
        command = law_.compute(t, y.head<4>());
        for (std::size_t i = 0; i < lanes; ++i) {
          if (done[i]) continue;
          recorders_[i].record_sample(actuator_clips(actuator.fin, y[4].get(i), command[0].get(i)) ||
                                      actuator_clips(actuator.cavitator, y[5].get(i), command[1].get(i)));
        }
      }
      const BasicPlaningContact<Batch> contact = plant_.contact(y, memory_.hermite(t - delay), gap);
      const Vec6<Batch> k1 = plant_.rates(y, contact.force, command);
      memory_.push(y.head<4>(), k1.head<4>());
      for (std::size_t i = 0; i < lanes; ++i) {
        if (done[i]) continue;
        const PlaningContact lane_contact{static_cast<PlaningMode>(static_cast<int>(contact.mode.get(i))),
                                          contact.offset.get(i), contact.immersion.get(i), contact.angle.get(i),
                                          contact.force.get(i)};
        recorders_[i].record_step(step, t, lane_of(y, i), lane_of(k1, i), lane_of(command, i), reference,
                                  lane_contact, gap.get(i));
      }
      if (step == total_steps_) {
        for (std::size_t i = 0; i < lanes; ++i) {
          if (!done[i]) recorders_[i].finish(t);
        }
        break;
      }
      const Vec4<Batch> delayed_mid = memory_.hermite(t + 0.5 * dt - delay);
      const Vec4<Batch> delayed_end = memory_.hermite(t + dt - delay);
      y = rk4_step(y, k1, dt, [&](double c, const Vec6<Batch>& stage) {
        return plant_.derivative(t + c * dt, stage, c < 1.0 ? delayed_mid : delayed_end, gap, command);
      });
      const double t_next = static_cast<double>(step + 1) * dt;
      reference = track.at(t_next);
      for (std::size_t i = 0; i < lanes; ++i) {
        if (done[i]) continue;
        const Vec6<double> lane_state = lane_of(y, i);
        if (divergence_of(lane_state, reference.z, max_depth_error_[i]) != Divergence::none) {
          done[i] = true;
          --running;
          recorders_[i].finish(t_next, divergence_reason(lane_state, reference.z, max_depth_error_[i]));
        }
      }
      if (running == 0) break;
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
  Batch nominal_gap_;
  FeedbackLinearizingLaw<Batch> law_;
  BasicStateHistory<Batch> memory_;
  std::vector<WallNoise> noise_;
  std::array<double, lanes> max_depth_error_{};
  std::vector<Recorder> recorders_;
};

}  // namespace

bool batchable(const Scenario& scenario) { return scenario.controller.type == "feedback_linearizing"; }

std::string batch_shape(const Scenario& scenario) {
  Scenario shape = scenario;
  shape.noise = NoiseParams{};
  shape.transom_radius.reset();
  shape.simulation.max_depth_error = SimulationOptions{}.max_depth_error;
  return to_toml(shape);
}

std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios) {
  std::vector<SimulationResult> results;
  if (scenarios.empty()) return results;
  const std::string shape = batch_shape(scenarios[0]);
  for (const Scenario& s : scenarios) {
    if (!batchable(s) || batch_shape(s) != shape) {
      throw std::invalid_argument("simulate_batch: the runs are not batchable runs of one shape");
    }
  }
  results.reserve(scenarios.size());
  for (std::size_t first = 0; first < scenarios.size(); first += lanes) {
    const std::span<const Scenario> group = scenarios.subspan(first, std::min(lanes, scenarios.size() - first));
    for (SimulationResult& r : LaneGroup(group).run(group.size())) results.push_back(std::move(r));
  }
  return results;
}

}  // namespace supercav
