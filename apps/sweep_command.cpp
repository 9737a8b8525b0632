#include "commands.hpp"

#include "supercav/batch_simulator.hpp"
#include "supercav/io.hpp"
#include "supercav/sweep.hpp"

#include <fmt/core.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <string_view>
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

// A word as the shell reads it back: quoted unless it is plainly safe.
std::string shell_word(std::string_view word) {
  const bool plain = !word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789._-+/=:,@%") == std::string_view::npos;
  if (plain) return std::string(word);
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// A signal handler reaches only static storage: the hint is composed once,
// before the sweep starts, and written with the async-signal-safe write().
std::string& interrupt_hint() {
  static std::string hint;
  return hint;
}

extern "C" void on_interrupt(int signal) {
  const std::string& hint = interrupt_hint();
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, hint.data(), hint.size());
  // Then end as the signal would have, so callers still see the interruption.
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// On Ctrl-C (or a plain kill), says how to finish the sweep from where it stopped.
void print_resume_on_interrupt(const std::string& file, const std::vector<std::string>& sets,
                               const std::filesystem::path& dir, std::string_view format_options) {
  std::string command = "supercav sweep " + shell_word(file);
  for (const std::string& set : sets) command += " --set " + shell_word(set);
  command += fmt::format(" --out {}{} --resume", shell_word(dir.string()), format_options);
  interrupt_hint() = fmt::format("\nsupercav: sweep interrupted; every finished chunk is kept. Continue with:\n  {}\n",
                                 command);
  for (const int signal : {SIGINT, SIGTERM}) {
    // A signal ignored at start (a background job) stays ignored.
    if (std::signal(signal, on_interrupt) == SIG_IGN) std::signal(signal, SIG_IGN);
  }
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  struct Args {
    std::string file;
    std::vector<std::string> sets;
    unsigned jobs = 0;
    std::optional<std::string> out;
    bool resume = false;
    std::string format = "csv";
    bool trajectories = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* command = app.add_subcommand("sweep", "run a parameter sweep or Monte Carlo study in parallel");
  command->add_option("FILE", args->file, "sweep TOML file (docs/studies.md)")->required();
  add_set_option(command, args->sets, "override a key of the base scenario, e.g. --set cavity.noise.amplitude=0.2");
  command->add_option("--jobs,-j", args->jobs, "parallel runs (0 or default: all cores)")
      ->check(count_in_range(0, max_jobs));
  command->add_option("--out", args->out, "output folder (default: out/<sweep name>, its name key or else the file stem)");
  command->add_flag("--resume", args->resume, "finish the interrupted sweep in the output folder");
  command->add_option("--format", args->format, "csv (results.csv) or hdf5 (also results.h5, typed columns)")
      ->type_name("csv|hdf5");
  command->add_flag("--trajectories", args->trajectories,
                    "with --format hdf5: every run's trajectory in results.h5 (simulated again after the sweep)");
  command->callback([&action, args] {
    action = [args] {
      std::vector<Override> overrides;
      for (const auto& text : args->sets) overrides.push_back(parse_override(text));
      if (args->format != "csv" && args->format != "hdf5") {
        throw InputError("--format", args->format, "expected csv or hdf5 (a sweep writes no .mat)");
      }
      const bool hdf5 = args->format == "hdf5";
      if (args->trajectories && !hdf5) throw InputError("--trajectories", args->format, "needs --format hdf5");
      const SweepPlan plan = load_sweep(args->file, overrides);
      print_warnings(sweep_warnings(plan, args->trajectories));
      const std::filesystem::path dir = output_folder(args->out, plan.name, max_folder_name);
      const bool interactive = ::isatty(::fileno(stderr)) != 0;
      // The exports are written at the end, so the resumed sweep must ask for them again.
      print_resume_on_interrupt(args->file, args->sets, dir,
                                hdf5 ? (args->trajectories ? " --format hdf5 --trajectories" : " --format hdf5") : "");
      SweepOptions options;
      options.threads = args->jobs;
      options.resume = args->resume;
      options.hdf5 = hdf5;
      options.trajectories = args->trajectories;
      if (interactive) options.on_progress = print_progress;
      const SweepOutcome outcome = run_sweep(plan, dir, options);
      const std::size_t simulated = outcome.total - outcome.resumed;
      // The lanes say which of the processor's vector units the batched runs used.
      const InstructionSet lanes = widest_batch_instruction_set();
      fmt::print(stderr,
                 "{}sweep '{}': {} runs ({} diverged, {} resumed) in {:.2f} s, {:.0f} runs/s on {} thread{} "
                 "({} lanes of {}) -> {}\n",
                 interactive ? "\r\x1b[K" : "", plan.name, outcome.total, outcome.diverged, outcome.resumed,
                 outcome.elapsed, outcome.elapsed > 0.0 ? static_cast<double>(simulated) / outcome.elapsed : 0.0,
                 outcome.threads, outcome.threads == 1 ? "" : "s", batch_lanes(lanes), instruction_set_name(lanes),
                 dir.string());
      return 0;
    };
  });
}

}  // namespace supercav::cli
