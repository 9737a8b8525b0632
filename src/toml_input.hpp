#pragma once
// TOML input for scenarios and sweeps: one parser entry point that checks the
// text before toml++ sees it, and one walk from tables to dotted keys.

#include "supercav/scenario.hpp"

// Compiled from its headers (the sanitizer and fuzz builds), toml++ gets its
// internal assertions off, as Debian builds its library: 3.3 trips them on some
// malformed input (a date-time without its digits, "[1, }") that it otherwise
// reports as a parse error. The sanitizers still watch its memory.
#if TOML_HEADER_ONLY && !defined(TOML_ASSERT)
#define TOML_ASSERT(expr) static_assert(true)
#endif
#include <toml++/toml.h>

#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// Deepest nesting of tables, arrays and dotted-key levels accepted. Scenario
/// keys have three levels and a sweep entry five; the limit keeps every
/// recursion (toml++'s parser and destructors) far from the stack's end.
inline constexpr int max_toml_depth = 32;

/// Parses TOML text; `source` names it in errors. Before toml++ runs, the text
/// is checked for size (max_input_bytes), nesting (max_toml_depth) and
/// characters toml++ 3.3 mishandles (non-ASCII outside strings and comments, a
/// comment inside a table header). Throws InputError(source, "line N", reason).
toml::table parse_toml(std::string_view text, std::string_view source);

/// A boolean, integer, float or string node as a FieldValue. Throws
/// InputError(source, key, "expected a number, boolean or name, got an array")
/// and the like otherwise.
FieldValue scalar_value(const toml::node& node, std::string_view source, std::string_view key);

/// One value of a TOML document under its dotted key ("vehicle.m").
struct TomlEntry {
  std::string key;
  const toml::node* node;
  toml::source_position position;
};

/// Whether `name` is a table that holds scenario keys ("actuator", "cavity.noise").
bool is_scenario_table(std::string_view name);

/// The leaves of `table` as dotted keys, in document order. A sub-table is
/// walked into, unless it is empty and inline (`{}`) or holds one of
/// `value_words` (a sweep's { from, to, count }): then it is itself a value.
/// An empty [header] is skipped when scenario keys lie under it ([vehicle]
/// with nothing yet) and is an entry otherwise, so that a misspelt table
/// ([actuators]) meets the caller's unknown-key check.
/// Throws InputError(source, key, ...) for a key spelled twice, quoted and dotted.
std::vector<TomlEntry> dotted_entries(const toml::table& table, std::string_view source,
                                      std::initializer_list<std::string_view> value_words = {});

}  // namespace supercav
