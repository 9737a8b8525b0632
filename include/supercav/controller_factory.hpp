#pragma once
/// Chooses the controller named by `controller.type`.

#include "supercav/controller.hpp"

#include <memory>
#include <string>
#include <vector>

namespace supercav {

/// The controller type names `make_controller` knows, the default first.
std::vector<std::string> controller_types();

/// Builds the controller `setup.params.type` names. Throws std::invalid_argument
/// for an unknown type (scenario validation reports it earlier, naming the key).
std::unique_ptr<Controller> make_controller(const ControllerSetup& setup);

}  // namespace supercav
