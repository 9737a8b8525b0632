#pragma once
/// Numbers and text as output files spell them: the shortest decimal that reads
/// back to the same double (std::to_chars), appended to a text buffer without
/// allocating per number; text as UTF-8, which JSON and TOML files must be.

#include <charconv>
#include <concepts>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace supercav {

/// Longest shortest-round-trip spelling of a double ("-2.2250738585072014e-308").
inline constexpr std::size_t max_number_chars = 24;

/// Longest decimal spelling of an integer: 20 digits of a 64-bit value and a sign.
inline constexpr std::size_t max_integer_chars = 21;

/// Writes the shortest decimal spelling of `value` that parses back to it exactly
/// (std::to_chars without a precision; "inf", "-inf", "nan" for non-finite values)
/// at `out`, which has room for max_number_chars; returns the end of the spelling.
char* write_number(char* out, double value);

/// Writes the decimal spelling of an integer at `out`, which has room for
/// max_integer_chars; returns the end of the spelling.
template <std::integral I>
char* write_integer(char* out, I value) {
  return std::to_chars(out, out + max_integer_chars, value).ptr;
}

/// `text` as well-formed UTF-8: each run of bytes that forms no UTF-8 character
/// (a file name's, say: names are bytes) becomes U+FFFD. Valid text is unchanged.
std::string utf8_text(std::string_view text);
/// Whether `text` is well-formed UTF-8.
inline bool is_utf8(std::string_view text) { return utf8_text(text) == text; }

/// JSON text indented by two, as the files and --json print it; text that is
/// not UTF-8 is written with U+FFFD (utf8_text) rather than refused.
std::string json_text(const nlohmann::ordered_json& value);

/// write_number at the end of a text.
void append_number(std::string& out, double value);
/// The fewest significant digits, `at_least` or more, at which |a| and |b|
/// read differently (max_digits10, 17, when even they do not).
int distinguishing_digits(double a, double b, int at_least);
/// A value beyond a limit and the limit, as a message prints them: the value
/// to 4 significant digits, the limit to 6, both to as many more as it takes
/// for the two to read differently ("1.0004 rad exceeds 1 rad", not "1 exceeds 1").
struct LimitTexts {
  std::string value;
  std::string limit;
};
LimitTexts limit_texts(double value, double limit);

/// write_integer at the end of a text.
template <std::integral I>
void append_integer(std::string& out, I value) {
  char digits[max_integer_chars];
  out.append(digits, write_integer(digits, value));
}

}  // namespace supercav
