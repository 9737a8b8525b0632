#include "supercav/field_problem.hpp"

#include <fmt/format.h>

namespace supercav {

std::optional<FieldProblem> first_not_positive(std::initializer_list<std::pair<std::string_view, double>> fields) {
  for (const auto& [key, value] : fields) {
    if (!(value > 0.0)) return FieldProblem{std::string(key), fmt::format("must be > 0, got {}", value)};
  }
  return std::nullopt;
}

std::optional<FieldProblem> first_negative(std::initializer_list<std::pair<std::string_view, double>> fields) {
  for (const auto& [key, value] : fields) {
    if (value < 0.0) return FieldProblem{std::string(key), fmt::format("must be >= 0, got {}", value)};
  }
  return std::nullopt;
}

}  // namespace supercav
