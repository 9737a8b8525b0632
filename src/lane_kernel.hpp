#pragma once
// The vector arithmetic of the batch engine (docs/speed.md): one step of a group
// of runs in the lanes of a batch, written once over the batch type and compiled
// for each instruction set the build offers (lane_kernel_*.cpp), chosen at run
// time. Only batch-typed code is instantiated here, so a file compiled for a
// wider instruction set shares no inline code with the rest of the library
// (the linker keeps one copy of such code, which could then hold instructions
// the processor lacks). The per-lane bookkeeping (noise, recorders, stop rule)
// stays in batch_simulator.cpp, compiled for the baseline.

#include "supercav/controller.hpp"
#include "supercav/feedback_linearizing_controller.hpp"
#include "supercav/history.hpp"
#include "supercav/integrator.hpp"
#include "supercav/plant.hpp"
#include "supercav/recorder.hpp"
#include "supercav/simulator.hpp"
#include "supercav/validity.hpp"

#include <array>
#include <cstddef>
#include <memory>

namespace supercav::detail {

/// Lanes of the widest batch (AVX-512).
inline constexpr std::size_t max_lanes = 8;
/// One double per lane.
using LaneDoubles = std::array<double, max_lanes>;

/// A step's values lane by lane, for the per-lane recorders and stop rule.
struct LaneValues {
  std::array<LaneDoubles, 6> state;    ///< the plant state y at the current time
  std::array<LaneDoubles, 6> rates;    ///< y' at the step start (the first RK4 stage)
  std::array<LaneDoubles, 2> command;  ///< the held command [delta_f, delta_c]
  LaneDoubles mode, offset, immersion, angle, force;  ///< the planing contact at the step start
  LaneDoubles events;     ///< 1 where the step start begins or ends planing or first leaves the envelope
  LaneDoubles diverging;  ///< 1 where the state at t + dt breaks a divergence rule
  std::array<LaneDoubles, RunningTotals<double>::size> totals;  ///< RunningTotals in for_each order, once stored
};

/// What a group's kernel is built from.
struct LaneKernelSetup {
  const Plant& plant;
  ControllerSetup controller;
  LaneDoubles nominal_gap;  ///< m, per lane
  double dt;                ///< s
  ValidityEnvelope envelope;
  LaneDoubles max_depth_error;  ///< m, per lane
};

/// One group's batch state and the parts of its step that the per-lane
/// bookkeeping interleaves with; each writes its results to values().
class LaneKernel {
 public:
  virtual ~LaneKernel();
  /// The paper's law on the state at t, tracking `reference` (the manoeuvre at
  /// t): a new held command, counted in the running lanes' totals.
  virtual void sample(double t, const ReferencePoint& reference) = 0;
  /// The contact and rates at the step start t with the wall gap (m) of each lane
  /// held over the step; stores the state in the cavity memory and adds the
  /// step to the running lanes' totals against `reference`. Returns whether a
  /// running lane has an event (values().events).
  virtual bool first_stage(double t, const LaneDoubles& gap, const ReferencePose& reference) = 0;
  /// The other RK4 stages: the state at t + dt, checked against the reference
  /// depth z_next (m) there. Returns whether a running lane diverges
  /// (values().diverging).
  virtual bool finish_step(double t, double z_next) = 0;
  /// Freezes the totals of a lane whose run stopped.
  virtual void stop_lane(std::size_t lane) = 0;
  /// Writes the totals to values().totals.
  virtual void store_totals() = 0;

  const LaneValues& values() const { return values_; }

 protected:
  LaneValues values_{};
};

/// The step for batches of type B (BatchOf<Arch>), started at the plant's
/// initial state.
template <class B>
class BatchLaneKernel final : public LaneKernel {
  static_assert(B::size <= max_lanes, "LaneValues holds at most max_lanes lanes");
  using Mask = typename B::batch_bool_type;

 public:
  explicit BatchLaneKernel(const LaneKernelSetup& setup)
      : plant_(setup.plant),
        envelope_(setup.envelope),
        newtons_per_unit_force_(force_scale(plant_.vehicle().params)),
        dt_(setup.dt),
        delay_(plant_.vehicle().delay),
        max_depth_error_(load(setup.max_depth_error)),
        law_(setup.controller, load(setup.nominal_gap)),
        memory_(dt_, delay_, Vec4<B>::Constant(B(0.0))),
        y_(plant_.initial_state().template cast<B>()),
        command_(y_.template tail<2>()) {
    store(y_, values_.state);
    store(command_, values_.command);
  }

  void sample(double t, const ReferencePoint& reference) override {
    command_ = law_.compute(t, y_.template head<4>(), reference);
    store(command_, values_.command);
    const ActuatorParams& actuator = plant_.actuator();
    totals_.add_sample(active_ != B(0.0), actuator_clips(actuator.fin, y_[4], command_[0]) ||
                                              actuator_clips(actuator.cavitator, y_[5], command_[1]));
  }

  bool first_stage(double t, const LaneDoubles& gap, const ReferencePose& reference) override {
    gap_ = load(gap);
    const BasicPlaningContact<B> contact = plant_.contact(y_, memory_.hermite(t - delay_), gap_);
    k1_ = plant_.rates(y_, contact.force, command_);
    memory_.push(y_.template head<4>(), k1_.template head<4>());
    store(k1_, values_.rates);
    contact.mode.store_unaligned(values_.mode.data());
    contact.offset.store_unaligned(values_.offset.data());
    contact.immersion.store_unaligned(values_.immersion.data());
    contact.angle.store_unaligned(values_.angle.data());
    contact.force.store_unaligned(values_.force.data());

    const Mask running = active_ != B(0.0);
    totals_.add(running, y_, k1_, B(reference.z), B(reference.theta), contact, newtons_per_unit_force_);
    const Vec4<B> x = y_.template head<4>();
    const Vec2<B> deflection = y_.template tail<2>();
    const Mask outside = outside_envelope(envelope_checks(envelope_, plant_.vehicle().params, x, deflection, contact));
    const Mask planing = contact.mode != B(0.0);
    const Mask events = running && ((planing ^ was_planing_) || (valid_ && outside));
    was_planing_ = planing;
    valid_ = valid_ && !outside;
    select(events, B(1.0), B(0.0)).store_unaligned(values_.events.data());
    return any(events);
  }

  bool finish_step(double t, double z_next) override {
    // Stages 2 and 3 share their time, so they share the delayed state.
    const Vec4<B> delayed_mid = memory_.hermite(t + 0.5 * dt_ - delay_);
    const Vec4<B> delayed_end = memory_.hermite(t + dt_ - delay_);
    y_ = rk4_step(y_, k1_, dt_, [&](double c, const Vec6<B>& stage) {
      return plant_.derivative(t + c * dt_, stage, c < 1.0 ? delayed_mid : delayed_end, gap_, command_);
    });
    store(y_, values_.state);
    const auto broken = divergence_rules(y_, B(z_next), max_depth_error_);
    const Mask diverging = (active_ != B(0.0)) && (broken[0] || broken[1] || broken[2]);
    select(diverging, B(1.0), B(0.0)).store_unaligned(values_.diverging.data());
    return any(diverging);
  }

  void stop_lane(std::size_t lane) override {
    LaneDoubles active{};
    active_.store_unaligned(active.data());
    active[lane] = 0.0;
    active_ = load(active);
  }

  void store_totals() override {
    std::size_t k = 0;
    totals_.for_each([&](const B& total) { total.store_unaligned(values_.totals[k++].data()); });
  }

 private:
  static B load(const LaneDoubles& values) { return B::load_unaligned(values.data()); }
  template <class Vector, std::size_t M>
  static void store(const Vector& v, std::array<LaneDoubles, M>& out) {
    for (std::size_t k = 0; k < M; ++k) v[static_cast<Eigen::Index>(k)].store_unaligned(out[k].data());
  }

  const Plant& plant_;
  ValidityEnvelope envelope_;
  double newtons_per_unit_force_;
  double dt_;
  double delay_;
  B max_depth_error_;
  FeedbackLinearizingLaw<B> law_;
  BasicStateHistory<B> memory_;
  Vec6<B> y_;
  Vec2<B> command_;
  Vec6<B> k1_;
  B gap_;
  RunningTotals<B> totals_;
  B active_ = B(1.0);  // 1 in the lanes whose run goes on
  Mask was_planing_ = Mask(false);
  Mask valid_ = Mask(true);  // not yet outside the envelope
};

// Kernels of the wider x86-64 instruction sets, each defined in a file compiled
// for its set (lane_kernel_avx2.cpp, lane_kernel_avx512.cpp).
std::unique_ptr<LaneKernel> make_avx2_kernel(const LaneKernelSetup& setup);
std::unique_ptr<LaneKernel> make_avx512_kernel(const LaneKernelSetup& setup);

}  // namespace supercav::detail
