#include "supercav/number_text.hpp"

#include <charconv>

namespace supercav {

char* write_number(char* out, double value) { return std::to_chars(out, out + max_number_chars, value).ptr; }

void append_number(std::string& out, double value) {
  char digits[max_number_chars];
  out.append(digits, write_number(digits, value));
}

}  // namespace supercav
