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

// A controller type, how to build it, and the scenario keys only it reads
// (prefixes; the other types ignore them).
struct ControllerEntry {
  std::string_view type;
  Builder build;
  std::array<std::string_view, 2> own_keys;
};

// A new controller is its own file and one line here.
constexpr std::array<ControllerEntry, 2> builders = {{
    {"feedback_linearizing", &build<FeedbackLinearizingController>,
     {"controller.gains.", "controller.planing_compensation"}},
    {"receding_horizon", &build<RecedingHorizonController>, {"controller.receding_horizon."}},
}};

}  // namespace

std::vector<std::string> controller_types() {
  std::vector<std::string> names;
  for (const ControllerEntry& entry : builders) names.emplace_back(entry.type);
  return names;
}

std::string_view controller_type_reading(std::string_view key) {
  for (const ControllerEntry& entry : builders) {
    for (const std::string_view prefix : entry.own_keys) {
      if (!prefix.empty() && key.starts_with(prefix)) return entry.type;
    }
  }
  return {};
}

std::unique_ptr<Controller> make_controller(const ControllerSetup& setup) {
  for (const ControllerEntry& entry : builders) {
    if (entry.type == setup.params.type) return entry.build(setup);
  }
  throw std::invalid_argument("unknown controller type '" + setup.params.type + "'");
}

}  // namespace supercav
