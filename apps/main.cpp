// supercav: simulation and analysis of a supercavitating vehicle under the
// switched feedback-linearising controller.

#include "commands.hpp"

#include "supercav/version.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <exception>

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
    return action();
  } catch (const supercav::InputError& e) {
    fmt::print(stderr, "supercav: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "supercav: error: {}\n", e.what());
    return 1;
  }
}
