#include "supercav/closed_loop.hpp"

#include "supercav/controller_factory.hpp"

namespace supercav {

namespace {

// The analysis can describe a vehicle whose inputs cannot be decoupled; the
// loop cannot fly it (no trim), which is an input error of the scenario.
Vehicle controllable_vehicle(const Scenario& scenario) {
  if (auto problem = flight_problem(scenario)) throw InputError(scenario.name, problem->key, problem->reason);
  return make_vehicle(scenario.vehicle, scenario.transom_radius);
}

}  // namespace

ClosedLoop::ClosedLoop(const Scenario& scenario, const ControllerBuilder& build_controller)
    : scenario_(scenario),
      plant_(controllable_vehicle(scenario), actuator_params(scenario.actuator)),
      sample_time_(controller_sample_time(scenario)),
      controller_(build_controller ? build_controller(controller_setup()) : make_controller(controller_setup())),
      simulator_(plant_, *controller_, scenario_.noise, scenario_.maneuver, scenario_.simulation, sample_time_) {}

ControllerSetup ClosedLoop::controller_setup() const {
  const Plant::State y0 = plant_.initial_state();
  return ControllerSetup{plant_.vehicle(), plant_.actuator(), scenario_.maneuver, scenario_.controller,
                         sample_time_,     Measurement{y0.head<4>(), y0.tail<2>()}};
}

SimulationResult simulate(const Scenario& scenario) { return ClosedLoop(scenario).simulator().run(); }

}  // namespace supercav
