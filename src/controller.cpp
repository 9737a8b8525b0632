#include "supercav/controller.hpp"

#include "supercav/controller_factory.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace supercav {

std::string delay_error_percentage_hint(double delay_error) {
  return fmt::format("the error is a fraction, not a percentage: {:g} % would be {:g}", delay_error, delay_error / 100.0);
}

std::optional<FieldProblem> ControllerParams::validate() const {
  const std::vector<std::string> types = controller_types();
  if (std::find(types.begin(), types.end(), type) == types.end()) {
    return FieldProblem{"controller.type",
                        fmt::format("unknown controller type '{}' (expected one of: {})", type, fmt::join(types, ", "))};
  }
  if (delay_error <= -1.0) {
    // -20 for -20 %: a percentage that would be a valid fraction.
    const std::string hint =
        delay_error < -1.0 && delay_error > -100.0 ? "; " + delay_error_percentage_hint(delay_error) : "";
    return FieldProblem{"controller.delay_error",
                        fmt::format("must be > -1 (the assumed delay must stay positive), got {}{}", delay_error, hint)};
  }
  return first_negative({{"controller.gains.k110", gains.k110},
                         {"controller.gains.k111", gains.k111},
                         {"controller.gains.k220", gains.k220},
                         {"controller.gains.k221", gains.k221}});
}

}  // namespace supercav
