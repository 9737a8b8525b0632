#include "commands.hpp"

#include "supercav/analysis.hpp"
#include "supercav/io.hpp"
#include "supercav/number_text.hpp"

#include <fmt/core.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace supercav::cli {

void add_analyze_command(CLI::App& app, Action& action) {
  struct Args {
    ScenarioArgs scenario;
    bool json = false;
    std::optional<std::string> bode;
    bool force = false;
    AnalysisOptions options{.planing_chart = true};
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
  CLI::Option* bode = command->add_option("--bode", args->bode,
                                          "also write the broken-loop frequency responses of both inputs to this CSV file")
                          ->type_name("FILE.csv");
  command->add_flag("--force", args->force, "replace the --bode file of an earlier analyze")->needs(bode);
  command->add_flag("--no-planing-chart", [args](std::int64_t) { args->options.planing_chart = false; },
                    "skip the planing loop's stability chart (delay error x actuator bandwidth)");
  command->callback([&action, args] {
    action = [args] {
      const Scenario scenario = load_scenario(args->scenario, ScenarioUse::analysed);
      if (args->bode) check_output_file(*args->bode, "--bode", args->force, bode_csv_header(), "a Bode CSV");
      const VehicleAnalysis analysis = analyze(scenario, args->options);
      if (args->bode) {
        if (!analysis.loop) throw InputError("--bode", *args->bode, "no loop to respond: " + analysis.loop_reason);
        try {
          replace_file(*args->bode, bode_csv(bode_points(*analysis.loop)));
        } catch (const std::runtime_error& error) {
          throw InputError("--bode", *args->bode, fmt::format("cannot be written: {}", error.what()));
        }
      }
      if (args->json) {
        fmt::print("{}\n", json_text(to_json(analysis)));
      } else {
        fmt::print("{}", format_report(analysis));
      }
      return 0;
    };
  });
}

}  // namespace supercav::cli
