#include "commands.hpp"

#include "supercav/analysis.hpp"

#include <fmt/core.h>

#include <memory>

namespace supercav::cli {

void add_analyze_command(CLI::App& app, Action& action) {
  struct Args {
    ScenarioArgs scenario;
    bool json = false;
    AnalysisOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* command = app.add_subcommand(
      "analyze", "relative degree, canonical form, closed loop, discrete zero dynamics and Proposition 1 (paper IV)");
  add_scenario_options(command, args->scenario);
  command->add_flag("--json", args->json, "print one JSON object instead of the report");
  // A tolerance must be positive and well below 1, or every matrix would count as zero.
  const CLI::Validator small_positive(
      [](std::string& text) -> std::string {
        double value = 0.0;
        return CLI::detail::lexical_cast(text, value) && value > 0.0 && value <= 1e-2
                   ? std::string()
                   : fmt::format("must be a number in (0, 0.01], got {}", text);
      },
      "in (0, 0.01]");
  command->add_option("--tol", args->options.rank_tolerance, "relative tolerance of the SVD rank decisions")
      ->check(small_positive)
      ->capture_default_str();
  command->add_option("--lie-tol", args->options.lie_tolerance,
                      "relative tolerance of the finite-difference Lie derivatives")
      ->check(small_positive)
      ->capture_default_str();
  command->callback([&action, args] {
    action = [args] {
      const Scenario scenario = load_scenario(args->scenario);
      if (args->json) {
        fmt::print("{}\n", analysis_json(scenario, args->options).dump(2));
      } else {
        fmt::print("{}", format_report(analyze(scenario, args->options)));
      }
      return 0;
    };
  });
}

}  // namespace supercav::cli
