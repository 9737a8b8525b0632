#include "supercav/number_text.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace supercav {

char* write_number(char* out, double value) { return std::to_chars(out, out + max_number_chars, value).ptr; }

void append_number(std::string& out, double value) {
  char digits[max_number_chars];
  out.append(digits, write_number(digits, value));
}

std::string beyond_limit_text(double value, double limit) {
  for (int digits = 4; digits < std::numeric_limits<double>::max_digits10; ++digits) {
    if (fmt::format("{:.{}g}", std::abs(value), digits) != fmt::format("{:.{}g}", std::abs(limit), digits)) {
      return fmt::format("{:.{}g}", value, digits);
    }
  }
  return fmt::format("{}", value);
}

}  // namespace supercav
