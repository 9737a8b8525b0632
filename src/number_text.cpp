#include "supercav/number_text.hpp"

#include <charconv>

namespace supercav {

void append_number(std::string& out, double value) {
  char digits[max_number_chars];
  const auto end = std::to_chars(digits, digits + sizeof digits, value).ptr;
  out.append(digits, end);
}

}  // namespace supercav
