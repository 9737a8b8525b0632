#pragma once
/// Chooses the controller named by `controller.type`.

#include "supercav/controller.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// The controller type names `make_controller` knows, the default first.
std::vector<std::string> controller_types();

/// The one controller type that reads `key` ("feedback_linearizing" for
/// controller.gains.* and controller.planing_compensation, "receding_horizon"
/// for controller.receding_horizon.*), or empty for a key every type may read.
std::string_view controller_type_reading(std::string_view key);

/// Builds the controller `setup.params.type` names. Throws std::invalid_argument
/// for an unknown type (scenario validation reports it earlier, naming the key).
std::unique_ptr<Controller> make_controller(const ControllerSetup& setup);

}  // namespace supercav
