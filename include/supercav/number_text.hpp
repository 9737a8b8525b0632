#pragma once
/// Numbers as output files spell them: the shortest decimal that reads back to
/// the same double (std::to_chars), appended to a text buffer without allocating
/// per number.

#include <charconv>
#include <concepts>
#include <string>

namespace supercav {

/// Longest shortest-round-trip spelling of a double ("-2.2250738585072014e-308").
inline constexpr std::size_t max_number_chars = 24;

/// Appends the shortest decimal spelling of `value` that parses back to it exactly
/// (std::to_chars without a precision; "inf", "-inf", "nan" for non-finite values).
void append_number(std::string& out, double value);

/// Appends the decimal spelling of an integer of any width or signedness.
template <std::integral I>
void append_integer(std::string& out, I value) {
  char digits[24];  // 20 digits of a 64-bit value and a sign
  const auto end = std::to_chars(digits, digits + sizeof digits, value).ptr;
  out.append(digits, end);
}

}  // namespace supercav
