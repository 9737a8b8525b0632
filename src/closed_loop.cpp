#include "supercav/closed_loop.hpp"

#include "supercav/controller_factory.hpp"

#include <fmt/format.h>

namespace supercav {

namespace {

// In exact arithmetic M^-1 B_wq is invertible for every valid vehicle (its
// determinant is -n C^2 V^4 / (L det M)); it turns singular numerically when a
// parameter far out of range overflows, underflows or leaves the fins without
// effect (vehicle.n = 1e-12).
InputError singular_decoupling(const Scenario& scenario) {
  const VehicleBlame blame = blame_vehicle_keys(scenario, has_invertible_decoupling);
  return InputError(scenario.name, blame.key,
                    fmt::format("{} the decoupling matrix M^-1 B_wq singular, so the inversion controller is undefined",
                                blame.cause));
}

// The analysis can describe a vehicle whose inputs cannot be decoupled; the
// loop cannot fly it (no trim), which is an input error of the scenario.
Vehicle controllable_vehicle(const Scenario& scenario) {
  Vehicle vehicle = make_vehicle(scenario.vehicle, scenario.transom_radius);
  if (!has_invertible_decoupling(vehicle.linear)) throw singular_decoupling(scenario);
  return vehicle;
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
