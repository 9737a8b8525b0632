// supercav: simulation and analysis of a supercavitating vehicle under the
// switched feedback-linearising controller.

#include "commands.hpp"

#include "supercav/input_checks.hpp"
#include "supercav/version.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

int main(int argc, char** argv) {
  CLI::App app{"supercav: dynamics and control of a supercavitating vehicle with cavity memory"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(supercav::version()), "print the version and exit");
  supercav::cli::Action action;
  supercav::cli::add_simulate_command(app, action);
  supercav::cli::add_analyze_command(app, action);
  supercav::cli::add_sweep_command(app, action);
  supercav::cli::add_boundary_command(app, action);
  supercav::cli::add_keys_command(app, action);

  // A misspelt or missing command, named with the ones there are.
  std::vector<std::string> commands;
  for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(command->get_name());
  }
  const std::string known = fmt::format("commands: {}; supercav --help", fmt::join(commands, ", "));
  if (argc < 2) {
    fmt::print(stderr, "supercav: error: a command is required ({})\n", known);
    return 2;
  }
  if (const std::string_view first = argv[1];
      !first.starts_with('-') && std::find(commands.begin(), commands.end(), first) == commands.end()) {
    const auto closest = std::min_element(commands.begin(), commands.end(), [&](const auto& a, const auto& b) {
      return supercav::edit_distance(first, a) < supercav::edit_distance(first, b);
    });
    const bool close = supercav::edit_distance(first, *closest) <= 2;
    fmt::print(stderr, "supercav: error: {}: unknown command{} ({})\n", first,
               close ? fmt::format("; did you mean {}?", *closest) : std::string(), known);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "supercav: error: {}\n", e.what());
    return 2;
  }
  try {
    const int code = action();
    // A short report sits in the buffer until here, where a full disk or a closed pipe shows.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      fmt::print(stderr, "supercav: error: stdout: write failed: {}\n", std::strerror(errno));
      return 1;
    }
    return code;
  } catch (const supercav::InputError& e) {
    fmt::print(stderr, "supercav: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "supercav: error: {}\n", e.what());
    return 1;
  }
}
