#include "commands.hpp"

#include "supercav/io.hpp"
#include "supercav/output.hpp"
#include "supercav/closed_loop.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <memory>

namespace supercav::cli {

void add_simulate_command(CLI::App& app, Action& action) {
  struct Args {
    ScenarioArgs scenario;
    std::optional<std::string> out;
    std::string format = "csv";
    bool force = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* command = app.add_subcommand("simulate", "run one closed-loop simulation and write its outputs");
  add_scenario_options(command, args->scenario);
  command->add_option("--out", args->out, "output folder (default: out/<scenario name>)");
  command->add_option("--format", args->format,
                      "csv: trajectory.csv, metrics.json, scenario.toml; mat: run.mat (MATLAB, Octave, scipy); "
                      "hdf5: run.h5; mat and hdf5 hold trajectory, metrics and scenario in one file")
      ->capture_default_str();
  command->add_flag("--force", args->force, "replace the run folder of an earlier run at --out");
  command->callback([&action, args] {
    action = [args] {
      const ExportFormat format = parse_export_format(args->format);
      const Scenario scenario = load_scenario(args->scenario, ScenarioUse::flown);
      const std::filesystem::path dir = output_folder(args->out, scenario.name, max_run_folder_name);
      // Refused before the run, not after it.
      checked_output_path(dir, run_folder_kind(), args->force);
      const SimulationResult result = simulate(scenario);
      write_run(dir, scenario, result, format, args->force);
      const Metrics& m = result.metrics;
      for (const std::string& warning : run_warnings(scenario.name, m)) {
        fmt::print(stderr, "supercav: warning: {}\n", warning);
      }
      // A diverged run's maxima are those of its last steps, so the line says so first.
      const std::string stopped = m.diverged ? fmt::format("diverged at t = {:g} s, ", m.diverged_at) : std::string();
      fmt::print("{}: {}max |z - z_ref| = {:.3g} m, max immersion = {:.4f} m, planing {:.1f} % of the time -> {}\n",
                 scenario.name, stopped, m.max_abs_z_error, m.max_immersion, 100.0 * m.planing_fraction, dir.string());
      return 0;
    };
  });
}

}  // namespace supercav::cli
