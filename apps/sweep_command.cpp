#include "commands.hpp"

#include "supercav/sweep.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <unistd.h>

namespace supercav::cli {

namespace {

// "\r" plus erase-line keeps the progress on one terminal line.
void print_progress(const SweepProgress& p) {
  const double rate = p.elapsed > 0.0 ? static_cast<double>(p.done_this_time) / p.elapsed : 0.0;
  const double left = rate > 0.0 ? static_cast<double>(p.total - p.done) / rate : 0.0;
  fmt::print(stderr, "\r\x1b[K{}/{} runs  {:.0f} runs/s  {:.1f} s left", p.done, p.total, rate, left);
  std::fflush(stderr);
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  struct Args {
    std::string file;
    std::vector<std::string> sets;
    unsigned jobs = 0;
    std::optional<std::string> out;
    bool resume = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* command = app.add_subcommand("sweep", "run a parameter sweep or Monte Carlo study in parallel");
  command->add_option("FILE", args->file, "sweep TOML file (docs/studies.md)")->required();
  command->add_option("--set", args->sets, "override a key of the base scenario, e.g. --set cavity.noise.amplitude=0.2")
      ->type_name("KEY=VALUE");
  command->add_option("--jobs,-j", args->jobs, "parallel runs (default: all cores)")->check(CLI::PositiveNumber);
  command->add_option("--out", args->out, "output folder (default: out/<sweep file stem>)");
  command->add_flag("--resume", args->resume, "finish the interrupted sweep in the output folder");
  command->callback([&action, args] {
    action = [args] {
      std::vector<Override> overrides;
      for (const auto& text : args->sets) overrides.push_back(parse_override(text));
      const SweepPlan plan = load_sweep(args->file, overrides);
      const std::filesystem::path dir =
          args->out ? std::filesystem::path(*args->out) : std::filesystem::path("out") / plan.name;
      const bool interactive = ::isatty(::fileno(stderr)) != 0;
      SweepOptions options;
      options.threads = args->jobs;
      options.resume = args->resume;
      if (interactive) options.on_progress = print_progress;
      const SweepOutcome outcome = run_sweep(plan, dir, options);
      const std::size_t simulated = outcome.total - outcome.resumed;
      fmt::print(stderr, "{}sweep '{}': {} runs ({} diverged, {} resumed) in {:.2f} s, {:.0f} runs/s on {} thread{} -> {}\n",
                 interactive ? "\r\x1b[K" : "", plan.name, outcome.total, outcome.diverged, outcome.resumed,
                 outcome.elapsed, outcome.elapsed > 0.0 ? static_cast<double>(simulated) / outcome.elapsed : 0.0,
                 outcome.threads, outcome.threads == 1 ? "" : "s", dir.string());
      return 0;
    };
  });
}

}  // namespace supercav::cli
