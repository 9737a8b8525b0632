#pragma once
/// The closed loop of one scenario: plant, controller (chosen by
/// `controller.type`, or one of the caller's) and the simulator that drives them.

#include "supercav/controller.hpp"
#include "supercav/plant.hpp"
#include "supercav/scenario.hpp"
#include "supercav/simulator.hpp"

#include <functional>
#include <memory>

namespace supercav {

/// Builds a controller for a setup; `make_controller` is the scenario's choice.
using ControllerBuilder = std::function<std::unique_ptr<Controller>(const ControllerSetup&)>;

/// Plant, controller and simulator for one scenario, built once and reusable:
/// `simulator().run()`, or `reset()` and `step()` by hand. The loop owns the one
/// vehicle model and the one sample time that plant, controller and simulator share.
class ClosedLoop {
 public:
  /// Throws InputError when the scenario's vehicle cannot be decoupled (the
  /// paper's controller and the trim need an invertible M^-1 B_wq).
  explicit ClosedLoop(const Scenario& scenario, const ControllerBuilder& build_controller = {});
  ClosedLoop(const ClosedLoop&) = delete;  // the parts refer to each other
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  const Plant& plant() const { return plant_; }
  Controller& controller() { return *controller_; }
  /// The simulator of this closed loop (it refers to the loop's plant and controller).
  Simulator& simulator() { return simulator_; }
  /// The setup the controller was built from.
  ControllerSetup controller_setup() const;

 private:
  Scenario scenario_;
  Plant plant_;
  double sample_time_;
  std::unique_ptr<Controller> controller_;
  Simulator simulator_;
};

/// Builds the closed loop for `scenario` and runs it.
SimulationResult simulate(const Scenario& scenario);

}  // namespace supercav
