#include "commands.hpp"

#include "supercav/boundary.hpp"
#include "supercav/number_text.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>

namespace supercav::cli {

namespace {

// Each value's runs are held in memory at once: a million is some hundreds of megabytes.
constexpr std::uint64_t max_seeds = 1'000'000;

// An end of the bracket, read as --set reads a value of `key`, so that "40Hz"
// gets the unit hint of that key.
double bracket_end(const std::string& text, std::string_view option, const std::string& key) {
  const FieldValue value = parse_value(text, option, key);
  if (const auto* number = std::get_if<double>(&value)) return *number;
  if (const auto* whole = std::get_if<std::int64_t>(&value)) return static_cast<double>(*whole);
  throw InputError(std::string(option), key, not_a_number_reason(value, key));
}

}  // namespace

void add_boundary_command(CLI::App& app, Action& action) {
  struct Args {
    ScenarioArgs scenario;
    BoundarySearch search;
    std::string from, to;
    std::optional<double> tolerance;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* command = app.add_subcommand(
      "boundary", "bisect one scenario key for the value where runs stop tracking the manoeuvre");
  add_scenario_options(command, args->scenario);
  command->add_option("--key", args->search.key, "real-valued scenario key to search, e.g. actuator.bandwidth")
      ->required();
  command->add_option("--from", args->from, "one end of the bracket")->required();
  command->add_option("--to", args->to, "the other end; exactly one end must track")->required();
  command->add_option("--tol", args->tolerance, "stop when the bracket is this narrow (default: |to - from| / 1000)");
  CLI::Option* seeds =
      command->add_option("--seeds", args->search.seeds, "evaluate every value on N noise seeds (default: one run)")
          ->check(count_in_range(1, max_seeds));
  command->add_option("--stable-fraction", args->search.stable_fraction,
                      "with --seeds: share of runs that must track (default 1)")
      ->needs(seeds);
  command->add_option("--max-z-error", args->search.criterion.max_z_error,
                      "a run tracks when it does not diverge, stays inside the validity envelope and max |z - z_ref| "
                      "stays below this, m (default 0.05)");
  command->add_flag("--allow-invalid", args->search.criterion.allow_invalid,
                    "count runs that leave the validity envelope as tracking (default: they do not track)");
  command->add_option("--jobs,-j", args->search.threads, "parallel runs per value with --seeds (0 or default: all cores)")
      ->check(count_in_range(0, max_jobs))
      ->needs(seeds);
  command->add_flag("--json", args->json, "print one JSON object instead of the summary");
  command->callback([&action, args] {
    action = [args] {
      for (const std::string& set : args->scenario.sets) {
        if (parse_override(set).key == args->search.key) {
          throw InputError("--set", args->search.key, "is searched by --key; it cannot also be set");
        }
      }
      args->search.from = bracket_end(args->from, "--from", args->search.key);
      args->search.to = bracket_end(args->to, "--to", args->search.key);
      const Scenario scenario = load_scenario(args->scenario, ScenarioUse::flown);
      print_warnings(boundary_warnings(scenario, args->search));
      const std::string source = args->scenario.file.value_or("<paper scenario>");
      args->search.tolerance = args->tolerance;
      // Both ends, then one value per halving of the bracket down to the tolerance.
      const double span = std::abs(args->search.to - args->search.from);
      const double tolerance = args->search.tolerance.value_or(span / 1000.0);
      const int expected = 2 + static_cast<int>(std::ceil(std::log2(std::max(1.0, span / tolerance))));
      const bool interactive = ::isatty(::fileno(stderr)) != 0;
      int evaluated = 0;
      if (interactive) {
        args->search.on_evaluation = [&](const BoundaryEvaluation& e) {
          fmt::print(stderr, "\r\x1b[K{}/{} values: {} = {:.6g} {} ({:.0f} % of runs track)", ++evaluated, expected,
                     args->search.key, e.value, e.stable ? "tracks" : "does not track", 100.0 * e.tracking_fraction);
          std::fflush(stderr);
        };
      }
      const BoundarySearch& search = args->search;
      const BoundaryResult result = find_tracking_boundary(scenario, source, search);
      if (interactive) fmt::print(stderr, "\r\x1b[K");
      if (args->json) {
        fmt::print("{}\n", json_text(boundary_json(search, result)));
        return 0;
      }
      const std::string seeds =
          search.seeds ? fmt::format(" in at least {:g} % of {} noise seeds", 100.0 * search.stable_fraction, search.seeds)
                       : std::string();
      fmt::print("{}: boundary at {:.6g} (tracks at {:.6g}, does not at {:.6g}; {} evaluations)\n", search.key,
                 result.boundary, result.stable, result.unstable, result.evaluations.size());
      fmt::print("tracking: no divergence, max |z - z_ref| < {:g} m{}{}\n", search.criterion.max_z_error,
                 search.criterion.allow_invalid ? "" : " and inside the validity envelope", seeds);
      return 0;
    };
  });
}

}  // namespace supercav::cli
