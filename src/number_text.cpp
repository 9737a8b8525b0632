#include "supercav/number_text.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace supercav {

char* write_number(char* out, double value) { return std::to_chars(out, out + max_number_chars, value).ptr; }

std::string utf8_text(std::string_view text) {
  // The JSON library's writer knows UTF-8 and can replace what is not; its
  // reader turns the quoted, escaped string back into the text.
  using nlohmann::json;
  const std::string quoted = json(std::string(text)).dump(-1, ' ', false, json::error_handler_t::replace);
  return json::parse(quoted).get<std::string>();
}

std::string json_text(const nlohmann::ordered_json& value) {
  return value.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

void append_number(std::string& out, double value) {
  char digits[max_number_chars];
  out.append(digits, write_number(digits, value));
}

int distinguishing_digits(double a, double b, int at_least) {
  int digits = at_least;
  while (digits < std::numeric_limits<double>::max_digits10 &&
         fmt::format("{:.{}g}", std::abs(a), digits) == fmt::format("{:.{}g}", std::abs(b), digits)) {
    ++digits;
  }
  return digits;
}

LimitTexts limit_texts(double value, double limit) {
  const int digits = distinguishing_digits(value, limit, 4);
  return {fmt::format("{:.{}g}", value, digits), fmt::format("{:.{}g}", limit, std::max(digits, 6))};
}

}  // namespace supercav
