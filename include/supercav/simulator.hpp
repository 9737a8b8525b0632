#pragma once
/// The closed-loop simulator: drives the plant, the integrator, the recorder and
/// the controller; owns time, the plant's cavity memory and the wall noise
/// (docs/model.md section 8).

#include "supercav/controller.hpp"
#include "supercav/history.hpp"
#include "supercav/noise.hpp"
#include "supercav/plant.hpp"
#include "supercav/recorder.hpp"
#include "supercav/reference.hpp"
#include "supercav/validity.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace supercav {

/// Time grid, divergence rule and record of a run (scenario sections [simulation]
/// and [output]).
struct SimulationOptions {
  double duration = 4.0;          ///< s
  double dt = 1e-4;               ///< RK4 step, s (<= tau)
  double max_depth_error = 5.0;   ///< m; |z - z_ref| beyond it ends the run as diverged
  int decimate = 10;              ///< every decimate-th step goes to the trajectory record
  ValidityEnvelope validity;      ///< scenario section [validity]

  /// The first setting out of range: duration, dt, max_depth_error > 0,
  /// decimate >= 1. dt against tau is checked with the vehicle.
  std::optional<FieldProblem> validate() const;
  /// Steps the run takes: duration / dt, or the next whole number when the
  /// duration falls between two steps.
  std::size_t total_steps() const;
  /// Whether the duration is a whole number of steps (to 1e-9 of a step).
  bool duration_is_whole_steps() const;
};

/// What a run returns: its metrics, its decimated trajectory and its planing
/// episodes (from every step).
struct SimulationResult {
  Metrics metrics;
  Trajectory trajectory;
  std::vector<PlaningEpisode> planing_episodes;
};

/// |theta| beyond it ends the run as diverged, rad.
inline constexpr double divergence_pitch = 1.0;

/// The rules of divergence, each of which ends a run.
enum class Divergence {
  none,        ///< the run may go on
  not_finite,  ///< a state component is not finite
  depth,       ///< |z - z_ref| > max_depth_error
  pitch,       ///< |theta| > divergence_pitch
};

/// Whether the state y at a step start breaks each rule, in the order of
/// Divergence after `none`, against the reference depth z_ref (m); per lane
/// for a Batch.
template <class T>
auto divergence_rules(const Vec6<T>& y, const T& z_ref, const T& max_depth_error) {
  auto finite = is_finite_of(y[0]);
  for (int k = 1; k < 6; ++k) finite = finite && is_finite_of(y[k]);
  return std::array{!finite, abs_of(y[0] - z_ref) > max_depth_error, abs_of(y[1]) > T(divergence_pitch)};
}

/// The first rule the state y at a step start breaks against the reference
/// depth z_ref (m). Inline and without text, since it runs every step.
inline Divergence divergence_of(const Plant::State& y, double z_ref, double max_depth_error) {
  const auto broken = divergence_rules(y, z_ref, max_depth_error);
  for (std::size_t k = 0; k < broken.size(); ++k) {
    if (broken[k]) return static_cast<Divergence>(k + 1);
  }
  return Divergence::none;
}

/// Why the run must stop, in words, or empty when divergence_of finds none.
std::string divergence_reason(const Plant::State& y, double z_ref, double max_depth_error);

/// Fixed-step RK4 of plant and actuators together. Delayed plant states at stage
/// times come from cubic Hermite interpolation of stored step-start states and
/// derivatives. The wall gap is drawn at the start of each step and held over it;
/// the controller is called every `sample_time` and its command held.
///
/// Divergence (a non-finite state, |z - z_ref| > max_depth_error, |theta| > 1 rad)
/// and a ControllerFailure end the run early with `Metrics::diverged` set and the
/// reason in `Metrics::stop_reason`: a result, not an error. The step start
/// whose sample failed is recorded with the command held from before.
class Simulator {
 public:
  /// Preconditions (checked by scenario validation): dt in (0, tau], sample_time
  /// a positive multiple of dt. Keeps references to `plant` and `controller`.
  Simulator(const Plant& plant, Controller& controller, const NoiseParams& noise, const ManeuverParams& maneuver,
            const SimulationOptions& options, double sample_time);

  /// Back to t = 0: the plant's initial state, empty memories and record.
  void reset();
  /// Advances one step; false once the run has finished or diverged.
  bool step();
  /// reset(), then step() until done.
  SimulationResult run();

  /// Time of the current step start, s. The index converts as a signed number
  /// (the same double below 2^63), which takes one instruction where an unsigned
  /// one takes a test and a branch.
  double time() const { return static_cast<double>(static_cast<std::int64_t>(step_index_)) * options_.dt; }
  /// Steps between controller samples, and the index of the last step.
  std::size_t steps_per_sample() const { return steps_per_sample_; }
  std::size_t total_steps() const { return total_steps_; }
  /// The run's metrics; complete once step() has returned false (the running
  /// totals enter when the run finishes).
  const Metrics& metrics() const { return recorder_.metrics(); }

 private:
  using State = Plant::State;
  Deflection sample_controller(double t, const State& y);
  void look_up_reference();

  const Plant& plant_;
  Controller& controller_;
  NoiseParams noise_params_;
  ReferenceTrack reference_track_;
  SimulationOptions options_;
  std::size_t steps_per_sample_;
  std::size_t total_steps_;

  // Per-run state.
  WallNoise noise_;
  StateHistory memory_;
  Recorder recorder_;
  State y_;
  Deflection command_;
  ReferencePose reference_;          // at the current step start
  ReferencePoint sample_reference_;  // in full, at the latest controller sample
  std::size_t step_index_ = 0;
  std::size_t next_sample_step_ = 0;  // a counter, not step_index_ % steps_per_sample_: no division per step
  bool done_ = false;
  // Why the latest sample failed, kept until the one recording path has recorded
  // its step start: a second copy of that path made g++ stop inlining the step.
  std::string controller_failure_;
};

}  // namespace supercav
