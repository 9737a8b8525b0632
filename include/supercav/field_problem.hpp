#pragma once
/// A failing range check of a parameter struct, named by its scenario key.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// The key checked, why it fails, and for a check that combines several keys
/// (dt <= tau = L/V, say) the other keys it depends on.
struct FieldProblem {
  std::string key;
  std::string reason;
  std::vector<std::string> related = {};
};

/// "must be > 0" for the first of `fields` (key, value) that is not positive.
std::optional<FieldProblem> first_not_positive(std::initializer_list<std::pair<std::string_view, double>> fields);

/// "must be >= 0" for the first of `fields` that is negative.
std::optional<FieldProblem> first_negative(std::initializer_list<std::pair<std::string_view, double>> fields);

}  // namespace supercav
