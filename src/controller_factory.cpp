#include "supercav/controller_factory.hpp"

#include "supercav/feedback_linearizing_controller.hpp"
#include "supercav/receding_horizon_controller.hpp"

#include <array>
#include <stdexcept>
#include <string_view>

namespace supercav {

namespace {

using Builder = std::unique_ptr<Controller> (*)(const ControllerSetup&);

template <class C>
std::unique_ptr<Controller> build(const ControllerSetup& setup) {
  return std::make_unique<C>(setup);
}

// A new controller is its own file and one line here.
constexpr std::array<std::pair<std::string_view, Builder>, 2> builders = {{
    {"feedback_linearizing", &build<FeedbackLinearizingController>},
    {"receding_horizon", &build<RecedingHorizonController>},
}};

}  // namespace

std::vector<std::string> controller_types() {
  std::vector<std::string> names;
  for (const auto& [name, builder] : builders) names.emplace_back(name);
  return names;
}

std::unique_ptr<Controller> make_controller(const ControllerSetup& setup) {
  for (const auto& [name, builder] : builders) {
    if (name == setup.params.type) return builder(setup);
  }
  throw std::invalid_argument("unknown controller type '" + setup.params.type + "'");
}

}  // namespace supercav
