#include "supercav/simulator.hpp"

#include "supercav/integrator.hpp"
#include "supercav/number_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace supercav {

namespace {

std::size_t whole_steps(double span, double dt) {
  return static_cast<std::size_t>(std::llround(span / dt));
}

// Relative to the count: duration / dt carries the rounding of both, so a
// whole number of steps may come out a few ulps off one.
constexpr double step_count_tolerance = 1e-9;

}  // namespace

std::size_t SimulationOptions::total_steps() const {
  const double steps = duration / dt;
  return static_cast<std::size_t>(std::ceil(steps - step_count_tolerance * std::max(1.0, steps)));
}

bool SimulationOptions::duration_is_whole_steps() const {
  const double steps = duration / dt;
  return std::abs(steps - std::round(steps)) <= step_count_tolerance * std::max(1.0, steps);
}

std::optional<FieldProblem> SimulationOptions::validate() const {
  if (auto problem = first_not_positive({{"simulation.duration", duration},
                                         {"simulation.dt", dt},
                                         {"simulation.max_depth_error", max_depth_error}})) {
    return problem;
  }
  if (decimate < 1) return FieldProblem{"output.decimate", fmt::format("must be >= 1, got {}", decimate)};
  return validity.validate();
}

std::string divergence_reason(const Plant::State& y, double z_ref, double max_depth_error) {
  switch (divergence_of(y, z_ref, max_depth_error)) {
    case Divergence::none:
      return {};
    case Divergence::not_finite:
      return "the state is not finite";
    case Divergence::depth: {
      const auto [error, limit] = limit_texts(std::abs(y[0] - z_ref), max_depth_error);
      return fmt::format("|z - z_ref| = {} m exceeds simulation.max_depth_error = {} m", error, limit);
    }
    case Divergence::pitch: {
      const auto [pitch, limit] = limit_texts(std::abs(y[1]), divergence_pitch);
      return fmt::format("|theta| = {} rad exceeds {} rad", pitch, limit);
    }
  }
  return {};
}

Simulator::Simulator(const Plant& plant, Controller& controller, const NoiseParams& noise,
                     const ManeuverParams& maneuver, const SimulationOptions& options, double sample_time)
    : plant_(plant),
      controller_(controller),
      noise_params_(noise),
      reference_track_(maneuver, plant.vehicle().linear.V),
      options_(options),
      steps_per_sample_(std::max<std::size_t>(1, whole_steps(sample_time, options.dt))),
      total_steps_(options.total_steps()),
      noise_(noise, options.dt),
      memory_(options.dt, plant.vehicle().delay, PlantState::Zero()),
      recorder_(plant.vehicle().params, options.validity, options.decimate, total_steps_) {
  reset();
}

void Simulator::reset() {
  noise_ = WallNoise(noise_params_, options_.dt);
  memory_.clear();
  controller_.reset();
  recorder_.reset();
  y_ = plant_.initial_state();
  command_ = y_.tail<2>();
  step_index_ = 0;
  next_sample_step_ = 0;
  done_ = false;
  look_up_reference();
}

// The reference at the step start, in full when the step samples the
// controller: the record, the divergence rule and the controller share it.
// Inline, since it runs every step.
[[gnu::always_inline]] inline void Simulator::look_up_reference() {
  const double t = time();
  if (step_index_ == next_sample_step_) {
    sample_reference_ = reference_track_.at(t);
    reference_ = {sample_reference_.z, sample_reference_.theta};
  } else {
    reference_ = reference_track_.pose_at(t);
  }
}

Deflection Simulator::sample_controller(double t, const State& y) {
  const Deflection command = controller_.compute(t, Measurement{y.head<4>(), y.tail<2>()}, sample_reference_);
  const ActuatorParams& actuator = plant_.actuator();
  recorder_.record_sample(actuator_clips(actuator.fin, y[4], command[0]) ||
                          actuator_clips(actuator.cavitator, y[5], command[1]));
  return command;
}

bool Simulator::step() {
  if (done_) return false;
  const double dt = options_.dt;
  const double t = time();
  const double delay = plant_.vehicle().delay;
  const double gap = plant_.vehicle().cavity.nominal_gap * (1.0 + noise_.advance());
  // A sample that fails still records its step start (with the command held
  // from before): the state the controller could not act on is part of the run.
  bool controller_failed = false;
  if (step_index_ == next_sample_step_) {
    next_sample_step_ += steps_per_sample_;
    try {
      command_ = sample_controller(t, y_);
    } catch (const ControllerFailure& failure) {
      controller_failure_ = fmt::format("controller: {}", failure.what());
      controller_failed = true;
    }
  }

  // The first stage doubles as the stored derivative of the cavity memory.
  const PlaningContact contact = plant_.contact(y_, memory_.hermite(t - delay), gap);
  const State k1 = plant_.rates(y_, contact.force, command_);
  memory_.push(y_.head<4>(), k1.head<4>());
  recorder_.record_step(step_index_, t, y_, k1, command_, reference_, contact, gap);

  if (controller_failed) {
    done_ = true;
    recorder_.finish(t, std::move(controller_failure_));
    return false;
  }
  if (step_index_ == total_steps_) {
    done_ = true;
    recorder_.finish(t);
    return false;
  }
  // Stages 2 and 3 share their time, so they share the delayed state.
  const PlantState delayed_mid = memory_.hermite(t + 0.5 * dt - delay);
  const PlantState delayed_end = memory_.hermite(t + dt - delay);
  y_ = rk4_step(y_, k1, dt, [&](double c, const State& y) {
    return plant_.derivative(t + c * dt, y, c < 1.0 ? delayed_mid : delayed_end, gap, command_);
  });
  ++step_index_;

  look_up_reference();
  if (divergence_of(y_, reference_.z, options_.max_depth_error) != Divergence::none) {
    done_ = true;
    recorder_.finish(time(), divergence_reason(y_, reference_.z, options_.max_depth_error));
    return false;
  }
  return true;
}

SimulationResult Simulator::run() {
  reset();
  while (step()) {
  }
  return {recorder_.metrics(), recorder_.take_trajectory(), recorder_.take_planing_episodes()};
}

}  // namespace supercav
