#pragma once
/// What a run leaves behind: the decimated trajectory and the metrics accumulated
/// over every step (docs/model.md section 8).

#include "supercav/planing.hpp"
#include "supercav/plant.hpp"
#include "supercav/reference.hpp"
#include "supercav/validity.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace supercav {

/// Trajectory columns, in file order. Units: SI, radians; mode as PlaningMode;
/// planing force in newtons.
inline constexpr std::array<std::string_view, 16> trajectory_columns = {
    "t", "z", "theta", "w", "q", "delta_f", "delta_c", "delta_f_cmd", "delta_c_cmd",
    "z_ref", "theta_ref", "mode", "immersion", "offset", "gap", "planing_force"};

/// Decimated record, one vector per column of `trajectory_columns`.
struct Trajectory {
  std::array<std::vector<double>, trajectory_columns.size()> columns;
  std::size_t rows() const { return columns[0].size(); }
};

/// One planing episode: consecutive steps in contact with a wall, from the
/// first planing step start to the first free-flight step start after it (or
/// the end of the run). A switch between walls without free flight in between
/// stays one episode, as Metrics::planing_episodes counts them.
struct PlaningEpisode {
  double start = 0.0;                              ///< s
  double end = 0.0;                                ///< s
  PlaningMode mode = PlaningMode::bottom_planing;  ///< the wall at the start
};

/// Scalar results of a run, accumulated over every step (not the decimated record).
struct Metrics {
  bool diverged = false;
  double diverged_at = 0.0;         ///< s; meaningful only when diverged
  std::string stop_reason;          ///< why a diverged run stopped; empty otherwise
  bool valid = true;                ///< the run stayed inside the validity envelope at every step
  double invalid_at = 0.0;          ///< s, first step outside the envelope; meaningful only when !valid
  std::string invalid_reason;       ///< the check that failed first; empty while valid
  double simulated_time = 0.0;      ///< s reached
  double rms_z_error = 0.0;         ///< m
  double max_abs_z_error = 0.0;     ///< m
  double max_abs_theta_error = 0.0; ///< rad
  double max_immersion = 0.0;       ///< m
  double planing_fraction = 0.0;    ///< share of steps in mode 1 or 2
  double top_planing_fraction = 0.0;///< share of steps in mode 2
  int planing_episodes = 0;         ///< entries from free flight into planing
  double max_abs_planing_force = 0.0; ///< N
  double max_abs_delta_f = 0.0;     ///< rad
  double max_abs_delta_c = 0.0;     ///< rad
  double max_abs_delta_f_rate = 0.0;///< rad/s, fin rate at the step starts
  double max_abs_delta_c_rate = 0.0;///< rad/s, cavitator rate at the step starts
  double clamped_fraction = 0.0;    ///< share of controller samples whose command the limits clipped
  double max_abs_q = 0.0;           ///< rad/s
};

/// Whether metric `name` has no value in `m`: the time of an event that did not
/// happen (diverged_at of a run that did not diverge, invalid_at of a valid run),
/// null in metrics.json and Python, NaN in the exports, empty in results.csv.
inline bool is_unset_event_time(const Metrics& m, std::string_view name) {
  return (name == "diverged_at" && !m.diverged) || (name == "invalid_at" && m.valid);
}

/// Whether metric `name` is an event time that a run may lack (is_unset_event_time).
inline bool is_event_time(std::string_view name) { return name == "diverged_at" || name == "invalid_at"; }

/// Calls f(name, value) for every metric in report order; `value` is a bool, an
/// int, a double or a std::string. The one list serves metrics.json, sweep rows
/// and Python.
template <class M, class F>
void for_each_metric(M&& m, F&& f) {
  f("diverged", m.diverged);
  f("diverged_at", m.diverged_at);
  f("stop_reason", m.stop_reason);
  f("valid", m.valid);
  f("invalid_at", m.invalid_at);
  f("invalid_reason", m.invalid_reason);
  f("simulated_time", m.simulated_time);
  f("rms_z_error", m.rms_z_error);
  f("max_abs_z_error", m.max_abs_z_error);
  f("max_abs_theta_error", m.max_abs_theta_error);
  f("max_immersion", m.max_immersion);
  f("planing_fraction", m.planing_fraction);
  f("top_planing_fraction", m.top_planing_fraction);
  f("planing_episodes", m.planing_episodes);
  f("max_abs_planing_force", m.max_abs_planing_force);
  f("max_abs_delta_f", m.max_abs_delta_f);
  f("max_abs_delta_c", m.max_abs_delta_c);
  f("max_abs_delta_f_rate", m.max_abs_delta_f_rate);
  f("max_abs_delta_c_rate", m.max_abs_delta_c_rate);
  f("clamped_fraction", m.clamped_fraction);
  f("max_abs_q", m.max_abs_q);
}

/// What every step and every controller sample add to the metrics: counts
/// (doubles count exactly below 2^53), the sum of squared depth errors and the
/// maxima; per lane for a Batch, so that the batch engine keeps them in its lanes.
template <class T>
struct RunningTotals {
  T steps = T(0.0), planing_steps = T(0.0), top_steps = T(0.0);
  T samples = T(0.0), clamped_samples = T(0.0);
  T sum_sq_z_error = T(0.0);  ///< m^2
  T max_abs_z_error = T(0.0), max_abs_theta_error = T(0.0), max_immersion = T(0.0), max_abs_planing_force = T(0.0);
  T max_abs_delta_f = T(0.0), max_abs_delta_c = T(0.0), max_abs_delta_f_rate = T(0.0), max_abs_delta_c_rate = T(0.0);
  T max_abs_q = T(0.0);

  /// How many totals for_each visits.
  static constexpr std::size_t size = 15;

  /// Calls f(total) for every total, in one fixed order.
  template <class F>
  void for_each(F&& f) {
    std::apply(
        [&](auto&... total) {
          static_assert(sizeof...(total) == size);
          (f(total), ...);
        },
        std::tie(steps, planing_steps, top_steps, samples, clamped_samples, sum_sq_z_error, max_abs_z_error,
                 max_abs_theta_error, max_immersion, max_abs_planing_force, max_abs_delta_f, max_abs_delta_c,
                 max_abs_delta_f_rate, max_abs_delta_c_rate, max_abs_q));
  }

  /// Adds a controller sample whose command the limits clipped where `clamped`.
  template <class Mask>
  void add_sample(const Mask& active, const Mask& clamped) {
    samples = samples + select(active, T(1.0), T(0.0));
    clamped_samples = clamped_samples + select(active && clamped, T(1.0), T(0.0));
  }

  /// Adds the step that starts at y (with its rates y') against the reference
  /// depth and pitch, in wall contact `contact`; `newtons` is the force scale.
  /// Lanes outside `active` keep their totals.
  template <class Mask>
  void add(const Mask& active, const Vec6<T>& y, const Vec6<T>& rates, const T& z_ref, const T& theta_ref,
           const BasicPlaningContact<T>& contact, double newtons) {
    const T z_error = y[0] - z_ref;
    const auto count = [&](T& total, const auto& counted) { total = total + select(active && counted, T(1.0), T(0.0)); };
    const auto raise = [&](T& maximum, const T& value) { maximum = select(active, max_of(maximum, value), maximum); };
    count(steps, active);
    count(planing_steps, contact.mode != ModeOf<T>(0));
    count(top_steps, contact.mode == ModeOf<T>(2));
    sum_sq_z_error = select(active, sum_sq_z_error + z_error * z_error, sum_sq_z_error);
    raise(max_abs_z_error, abs_of(z_error));
    raise(max_abs_theta_error, abs_of(y[1] - theta_ref));
    raise(max_immersion, contact.immersion);
    raise(max_abs_planing_force, abs_of(contact.force * T(newtons)));
    raise(max_abs_delta_f, abs_of(y[4]));
    raise(max_abs_delta_c, abs_of(y[5]));
    raise(max_abs_delta_f_rate, abs_of(rates[4]));
    raise(max_abs_delta_c_rate, abs_of(rates[5]));
    raise(max_abs_q, abs_of(y[3]));
  }
};

/// Accumulates the metrics and the planing episodes of every step and the
/// trajectory of every `decimate`-th step (and the last), and checks every step
/// against the validity envelope until the first violation. The trajectory is
/// reserved once per run; the episodes have room for `reserved_episodes` and
/// grow (amortised, only when an episode begins) beyond that, so steps do not
/// allocate.
class Recorder {
 public:
  Recorder(const VehicleParams& vehicle, const ValidityEnvelope& envelope, int decimate, std::size_t total_steps);

  /// Bytes the trajectory record reserves for a run of `total_steps`.
  static std::size_t reserved_bytes(int decimate, std::size_t total_steps) {
    return reserved_rows(static_cast<std::size_t>(decimate), total_steps) * trajectory_columns.size() * sizeof(double);
  }

  /// Empties the record for a new run.
  void reset();

  /// The state at the start of step `step` (time t): y, its rates, the held
  /// command, the reference, the wall contact and the gap. Steps come in
  /// order, 0, 1, 2, ..., once each.
  void record_step(std::size_t step, double t, const Plant::State& y, const Plant::State& rates,
                   const Deflection& command, const ReferencePose& reference, const PlaningContact& contact,
                   double gap) {
    totals_.add(true, y, rates, reference.z, reference.theta, contact, newtons_per_unit_force_);
    record_events(step, t, y, command, reference, contact, gap);
  }

  /// What record_step notes beyond the running totals: planing episodes, the
  /// validity check and the decimated row. The batch engine, which keeps the
  /// totals in its lanes, calls it only at row steps and at steps that begin or
  /// end planing or first leave the envelope, which is all it needs. Inline,
  /// since it runs every step; what happens only at some steps is out of line.
  void record_events(std::size_t step, double t, const Plant::State& y, const Deflection& command,
                     const ReferencePose& reference, const PlaningContact& contact, double gap) {
    if ((contact.mode != PlaningMode::free_flight) != was_planing_) note_planing_change(t, contact.mode);
    if (!violation_ && outside_envelope(envelope_checks<double>(envelope_, vehicle_, y.head<4>(), y.tail<2>(), contact))) {
      note_violation(t, y, contact);
    }
    if (records_row(step)) record_row(step, t, y, command, reference, contact, gap);
  }

  /// Whether step `step` has a row in the trajectory: every decimate-th from
  /// step 0, and the last.
  bool records_row(std::size_t step) const { return step == next_row_step_ || step == total_steps_; }

  /// Replaces the running totals (steps and samples) by a lane's of the batch
  /// engine, before finish().
  void set_running_totals(const RunningTotals<double>& totals) { totals_ = totals; }

  /// A controller sample; `clamped` when the limits clipped its command.
  void record_sample(bool clamped) { totals_.add_sample(true, clamped); }

  /// Ends the run at time t; a non-empty `stop_reason` marks it diverged.
  void finish(double t, std::string stop_reason = {});

  /// The metrics; complete once finish() was called (the running totals enter there).
  const Metrics& metrics() const { return metrics_; }
  /// Moves the trajectory out (the recorder is then empty until reset()).
  Trajectory take_trajectory() { return std::move(trajectory_); }
  /// Moves the planing episodes out, in time order; complete once finish() was called.
  std::vector<PlaningEpisode> take_planing_episodes() { return std::move(episodes_); }

  /// Episodes the recorder has room for before it allocates.
  static constexpr std::size_t reserved_episodes = 256;

 private:
  // Every decimate-th step from step 0, and the last one.
  static std::size_t reserved_rows(std::size_t decimate, std::size_t total_steps) {
    return total_steps / decimate + 2;
  }
  // The parts of record_events for the steps that need them.
  void note_planing_change(double t, PlaningMode mode);
  void note_violation(double t, const Plant::State& y, const PlaningContact& contact);
  void record_row(std::size_t step, double t, const Plant::State& y, const Deflection& command,
                  const ReferencePose& reference, const PlaningContact& contact, double gap);
  VehicleParams vehicle_;
  ValidityEnvelope envelope_;
  double newtons_per_unit_force_;
  std::size_t decimate_;
  std::size_t total_steps_;
  Metrics metrics_;
  Trajectory trajectory_;
  std::optional<ValidityViolation> violation_;  // the first one; formatted by finish()
  std::vector<PlaningEpisode> episodes_;
  bool was_planing_ = false;
  RunningTotals<double> totals_;
  std::size_t next_row_step_ = 0;  // the next multiple of decimate_, counted rather than divided for
};

}  // namespace supercav
