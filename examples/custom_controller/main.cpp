// A controller of one's own, built against the installed supercav library: the
// paper's law with its command kept inside what the actuators accept at the
// sample's start (deflection limit, and the deflection the rate limit lets the
// lag reach), flown under +-0.5 rad and 50 rad/s next to the paper's controller.
// Both lose the manoeuvre there: respecting the limits sample by sample is not
// enough (see the receding-horizon controller for one that plans within them).

#include <supercav/closed_loop.hpp>
#include <supercav/feedback_linearizing_controller.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

namespace {

using namespace supercav;

class RespectfulController final : public Controller {
 public:
  explicit RespectfulController(const ControllerSetup& setup) : paper_(setup), actuator_(setup.actuator) {}

  Deflection compute(double t, const Measurement& measured, const ReferencePoint& reference) override {
    const Deflection wanted = paper_.compute(t, measured, reference);
    return Deflection(reachable(actuator_.fin, measured.delta[0], wanted[0]),
                      reachable(actuator_.cavitator, measured.delta[1], wanted[1]));
  }
  void reset() override { paper_.reset(); }

 private:
  // The command nearest `wanted` that neither clip of the actuator changes.
  static double reachable(const ActuatorChannel& channel, double delta, double wanted) {
    double command = clip(wanted, channel.max_deflection);
    if (channel.max_rate) {
      const double step = *channel.max_rate / channel.bandwidth;  // the lag's rate is bandwidth * (command - delta)
      command = std::clamp(command, delta - step, delta + step);
    }
    return command;
  }

  FeedbackLinearizingController paper_;
  const ActuatorParams& actuator_;
};

void report(const char* name, const Metrics& m) {
  std::printf("%-22s diverged=%d max|z-z_ref|=%.4g m max immersion=%.4g m clamped=%.3f\n", name, m.diverged,
              m.max_abs_z_error, m.max_immersion, m.clamped_fraction);
}

}  // namespace

int main() {
  Scenario scenario = paper_scenario();
  scenario.actuator.max_deflection = 0.5;
  scenario.actuator.max_rate = 50.0;
  const Metrics paper = simulate(scenario).metrics;
  ClosedLoop loop(scenario, [](const ControllerSetup& setup) { return std::make_unique<RespectfulController>(setup); });
  const Metrics own = loop.simulator().run().metrics;
  report("feedback_linearizing", paper);
  report("respectful (example)", own);
  // The example's controller never asks for what the actuators cannot do.
  return own.clamped_fraction == 0.0 ? 0 : 1;
}
