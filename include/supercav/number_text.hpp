#pragma once
/// Numbers as output files spell them: the shortest decimal that reads back to
/// the same double (std::to_chars), appended to a text buffer without allocating
/// per number.

#include <string>

namespace supercav {

/// Longest shortest-round-trip spelling of a double ("-2.2250738585072014e-308").
inline constexpr std::size_t max_number_chars = 24;

/// Appends the shortest decimal spelling of `value` that parses back to it exactly
/// (std::to_chars without a precision; "inf", "-inf", "nan" for non-finite values).
void append_number(std::string& out, double value);

/// Appends the decimal spelling of an integer.
void append_integer(std::string& out, long long value);

}  // namespace supercav
