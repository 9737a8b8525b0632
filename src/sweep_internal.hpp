#pragma once
// Helpers shared by the parts of the sweep library: the plan (sweep_plan.cpp),
// the pool (sweep_pool.cpp), the results store (sweep_results.cpp) and the
// summary (sweep_summary.cpp).

#include "supercav/sweep.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace supercav::sweep_detail {

// Ten million runs take about half a day on two cores; more is a typo, and would
// only exhaust memory while the plan is checked.
inline constexpr std::int64_t max_runs = 10'000'000;

[[noreturn]] inline void fail(std::string_view source, std::string_view key, std::string reason) {
  throw InputError(std::string(source), std::string(key), std::move(reason));
}

/// A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csv_cell(std::string_view text);

/// The value as a results.csv cell: value_text, with names as CSV cells.
std::string csv_value(const FieldValue& value);

/// The cells of a line as written (a quoted cell keeps its quotes).
std::vector<std::string_view> split_fields(std::string_view line);

/// The whole of `text` as a double (std::from_chars: subnormals and the
/// shortest round-trip spellings read back exactly); nullopt otherwise.
std::optional<double> parse_number(std::string_view text);

/// `requested` threads, or every core for 0.
unsigned thread_count(unsigned requested);

/// The header line of results.csv, with its newline.
std::string header_line(const SweepPlan& plan);

}  // namespace supercav::sweep_detail
