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
};

/// One group's batch state and the three parts of its step that the per-lane
/// bookkeeping interleaves with; each writes its results to values().
class LaneKernel {
 public:
  virtual ~LaneKernel();
  /// The paper's law on the state at t: a new held command.
  virtual void sample(double t) = 0;
  /// The contact and rates at the step start t with the wall gap (m) of each lane
  /// held over the step; stores the state in the cavity memory.
  virtual void first_stage(double t, const LaneDoubles& gap) = 0;
  /// The other RK4 stages: the state at t + dt.
  virtual void finish_step(double t) = 0;

  const LaneValues& values() const { return values_; }

 protected:
  LaneValues values_{};
};

/// The step for batches of type B (BatchOf<Arch>), started at the plant's
/// initial state.
template <class B>
class BatchLaneKernel final : public LaneKernel {
  static_assert(B::size <= max_lanes, "LaneValues holds at most max_lanes lanes");

 public:
  BatchLaneKernel(const Plant& plant, const ControllerSetup& setup, const LaneDoubles& nominal_gap, double dt)
      : plant_(plant),
        dt_(dt),
        delay_(plant.vehicle().delay),
        law_(setup, load(nominal_gap)),
        memory_(dt, delay_, Vec4<B>::Constant(B(0.0))),
        y_(plant.initial_state().cast<B>()),
        command_(y_.template tail<2>()) {
    store(y_, values_.state);
    store(command_, values_.command);
  }

  void sample(double t) override {
    command_ = law_.compute(t, y_.template head<4>());
    store(command_, values_.command);
  }

  void first_stage(double t, const LaneDoubles& gap) override {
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
  }

  void finish_step(double t) override {
    // Stages 2 and 3 share their time, so they share the delayed state.
    const Vec4<B> delayed_mid = memory_.hermite(t + 0.5 * dt_ - delay_);
    const Vec4<B> delayed_end = memory_.hermite(t + dt_ - delay_);
    y_ = rk4_step(y_, k1_, dt_, [&](double c, const Vec6<B>& stage) {
      return plant_.derivative(t + c * dt_, stage, c < 1.0 ? delayed_mid : delayed_end, gap_, command_);
    });
    store(y_, values_.state);
  }

 private:
  static B load(const LaneDoubles& values) { return B::load_unaligned(values.data()); }
  template <class Vector, std::size_t M>
  static void store(const Vector& v, std::array<LaneDoubles, M>& out) {
    for (std::size_t k = 0; k < M; ++k) v[static_cast<Eigen::Index>(k)].store_unaligned(out[k].data());
  }

  const Plant& plant_;
  double dt_;
  double delay_;
  FeedbackLinearizingLaw<B> law_;
  BasicStateHistory<B> memory_;
  Vec6<B> y_;
  Vec2<B> command_;
  Vec6<B> k1_;
  B gap_;
};

// Kernels of the wider x86-64 instruction sets, each defined in a file compiled
// for its set (lane_kernel_avx2.cpp, lane_kernel_avx512.cpp); arguments as
// BatchLaneKernel's.
std::unique_ptr<LaneKernel> make_avx2_kernel(const Plant& plant, const ControllerSetup& setup,
                                             const LaneDoubles& nominal_gap, double dt);
std::unique_ptr<LaneKernel> make_avx512_kernel(const Plant& plant, const ControllerSetup& setup,
                                               const LaneDoubles& nominal_gap, double dt);

}  // namespace supercav::detail
