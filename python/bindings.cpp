// supercav._supercav: thin pybind11 bindings over the C++ library. The Python
// package (supercav/__init__.py) shapes these into the public API. Bad input
// arrives as ValueError with the CLI's message; the GIL is released while C++ runs.

#include "supercav/analysis.hpp"
#include "supercav/closed_loop.hpp"
#include "supercav/boundary.hpp"
#include "supercav/input_checks.hpp"
#include "supercav/output.hpp"
#include "supercav/quantities.hpp"
#include "supercav/io.hpp"
#include "supercav/scenario.hpp"
#include "supercav/sweep.hpp"
#include "supercav/version.hpp"

#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <type_traits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace py = pybind11;
using namespace supercav;

namespace {

// Overrides as Python gives them: (key, TOML literal, source), the source naming
// the argument in messages ("supercav.simulate keyword argument").
using OverrideTriples = std::vector<std::tuple<std::string, std::string, std::string>>;

std::vector<Override> to_overrides(const OverrideTriples& triples) {
  std::vector<Override> overrides;
  overrides.reserve(triples.size());
  for (const auto& [key, value, source] : triples) overrides.push_back({key, value, source});
  return overrides;
}

// The keys the caller's keyword arguments set (analysis_warnings names those the analysis does not read).
std::vector<std::string> override_keys(const OverrideTriples& triples) {
  std::vector<std::string> keys;
  for (const auto& triple : triples) keys.push_back(std::get<0>(triple));
  return keys;
}

// A numpy array that owns `values` without copying them.
py::array_t<double> adopt(std::vector<double>&& values) {
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule release(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>(static_cast<py::ssize_t>(owned->size()), owned->data(), release);
}

// The typed analysis tree as Python values: objects as dicts, lists as lists,
// matrices as 2-D float arrays and eigenvalue lists as complex arrays.
py::object python_value(const nlohmann::ordered_json& j) {
  using Type = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case Type::null: return py::none();
    case Type::boolean: return py::bool_(j.get<bool>());
    case Type::number_integer: return py::int_(j.get<std::int64_t>());
    case Type::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case Type::number_float: return py::float_(j.get<double>());
    case Type::string: return py::str(j.get_ref<const std::string&>());
    case Type::array: {
      py::list out;
      for (const auto& item : j) out.append(python_value(item));
      return std::move(out);
    }
    case Type::object: {
      py::dict out;
      for (const auto& [key, item] : j.items()) out[py::str(key)] = python_value(item);
      return std::move(out);
    }
    case Type::binary:
      return std::visit(
          [](const auto& array) -> py::object {
            if constexpr (std::is_same_v<std::decay_t<decltype(array)>, Eigen::MatrixXd>) {
              return py::cast(array);  // a copy as a 2-D float64 array (pybind11/eigen.h)
            } else {
              py::array_t<std::complex<double>> out(static_cast<py::ssize_t>(array.size()));
              std::copy(array.begin(), array.end(), out.mutable_data());
              return std::move(out);
            }
          },
          array_of(j.get_binary()));
    case Type::discarded: break;
  }
  throw std::logic_error("python_value: a discarded JSON value");
}

py::object field_value(const std::optional<FieldValue>& value) {
  if (!value) return py::none();
  return std::visit([](auto v) -> py::object { return py::cast(v); }, *value);
}

// The resolved scenario as a nested dict of its keys (unset optionals: None).
py::dict scenario_dict(const Scenario& scenario) {
  py::dict root;
  for (const auto& key : scenario_keys()) {
    py::dict table = root;
    std::string_view rest = key;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      const py::str part(std::string(rest.substr(0, dot)));
      if (!table.contains(part)) table[part] = py::dict();
      table = table[part].cast<py::dict>();
      rest.remove_prefix(dot + 1);
    }
    table[py::str(std::string(rest))] = field_value(get_field(scenario, key));
  }
  return root;
}

py::dict metrics_dict(const Metrics& metrics) {
  py::dict d;
  for_each_metric(metrics, [&](std::string_view name, auto value) {
    if (is_unset_event_time(metrics, name)) d[py::str(std::string(name))] = py::none();
    else d[py::str(std::string(name))] = value;
  });
  return d;
}

// A controller written in Python: fn(t, x, history) returns [delta_f, delta_c].
// x is the measurement [z, theta, w, q, delta_f, delta_c]; history is a read-only
// view of the earlier samples, rows [t, z, theta, w, q, delta_f, delta_c], in a
// buffer sized once for the whole run. Exceptions raised by fn propagate and end
// the run.
class PythonController final : public Controller {
 public:
  static constexpr py::ssize_t columns = 7;

  PythonController(py::function fn, py::ssize_t max_samples)
      : fn_(std::move(fn)), history_(std::vector<py::ssize_t>{max_samples, columns}) {}
  Deflection compute(double t, const Measurement& measured, const ReferencePoint& /*reference*/) override {
    py::gil_scoped_acquire gil;
    std::array<double, columns> row = {t, measured.x[0], measured.x[1], measured.x[2], measured.x[3],
                                       measured.delta[0], measured.delta[1]};
    py::array_t<double> x(6, row.data() + 1);
    const py::object view = history_[py::slice(0, count_, 1)];
    view.attr("flags").attr("writeable") = false;
    const py::object out = fn_(t, x, view);
    // Two real numbers in a row: not booleans (True would fly as 1 rad), nor a 2x1 column.
    const py::array given = py::array::ensure(out);
    const char kind = given ? given.dtype().kind() : 'O';
    if (!given || given.ndim() != 1 || given.shape(0) != 2 || (kind != 'f' && kind != 'i' && kind != 'u')) {
      throw py::type_error("controller: expected two deflections [delta_f, delta_c] (rad), got " +
                           py::repr(out).cast<std::string>());
    }
    const py::array_t<double, py::array::forcecast> as_double(given);
    const Deflection command(as_double.at(0), as_double.at(1));
    if (!command.allFinite()) {
      throw py::value_error(fmt::format("controller: returned a non-finite deflection [{}, {}] at t = {} s", command[0],
                                        command[1], t));
    }
    if (count_ < history_.shape(0)) {
      std::copy(row.begin(), row.end(), history_.mutable_data(count_, 0));
      ++count_;
    }
    return command;
  }
  void reset() override { count_ = 0; }

 private:
  py::function fn_;
  py::array_t<double> history_;
  py::ssize_t count_ = 0;
};
py::list quantity_list(std::span<const Quantity> table) {
  py::list out;
  for (const Quantity& q : table) {
    py::dict entry;
    entry["name"] = std::string(q.name);
    entry["label"] = std::string(q.label);
    entry["symbol"] = std::string(q.symbol);
    entry["unit"] = std::string(q.unit);
    entry["meaning"] = std::string(q.meaning);
    out.append(entry);
  }
  return out;
}

Scenario read_scenario(const std::optional<std::string>& toml_text, const std::optional<std::filesystem::path>& file,
                       const std::string& source, const OverrideTriples& sets,
                       ScenarioUse use = ScenarioUse::analysed) {
  const auto overrides = to_overrides(sets);
  if (toml_text) return parse_scenario(*toml_text, source, overrides, {}, use);
  return load_scenario(file, overrides, use);
}

}  // namespace

PYBIND11_MODULE(_supercav, m) {
  m.doc() = "C++ engine of supercav (use the supercav package, not this module)";
  const py::exception<InputError>& input_error = py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  // Bad input that has no key of a scenario to name, raised as supercav.InputError all the same.
  const auto refuse = [&input_error](const std::string& message) {
    PyErr_SetString(input_error.ptr(), message.c_str());
    throw py::error_already_set();
  };

  m.def("trajectory_columns", [] {
    std::vector<std::string> names(trajectory_columns.begin(), trajectory_columns.end());
    return names;
  });

  m.def("scenario_keys", &scenario_keys, "All scenario keys, in file order.");
  m.def("read_input_file", [](const std::filesystem::path& file) { return read_input_file(file); }, py::arg("file"),
        "The text of an input file, refused as the command line refuses it (a folder, a FIFO, too large).");
  m.def("version", [] { return std::string(version()); }, "The engine's version.");
  m.def(
      "quantities",
      [] {
        py::dict tables;
        tables["keys"] = quantity_list(scenario_key_quantities);
        tables["metrics"] = quantity_list(metric_quantities);
        tables["columns"] = quantity_list(trajectory_quantities);
        return tables;
      },
      "Label, symbol, unit and meaning of every scenario key, metric and trajectory column.");
  m.attr("default_tracking_limit") = TrackingCriterion{}.max_z_error;
  m.def(
      "tracks",
      [refuse](const py::dict& columns, double max_z_error, bool allow_invalid) {
        if (!(max_z_error > 0.0 && std::isfinite(max_z_error))) {
          refuse(fmt::format("tracks: max_z_error must be a finite number of metres > 0, got {}", max_z_error));
        }
        // Every numeric metric the criterion might read, by name; text metrics are not criteria.
        std::vector<std::pair<std::string, py::array_t<double, py::array::forcecast>>> metric_columns;
        for_each_metric(Metrics{}, [&](std::string_view name, const auto& value) {
          if constexpr (std::is_arithmetic_v<std::decay_t<decltype(value)>>) {
            const py::str key{std::string(name)};
            if (!columns.contains(key)) refuse("tracks: no column '" + std::string(name) + "'");
            metric_columns.emplace_back(std::string(name), py::array_t<double, py::array::forcecast>(columns[key]));
          }
        });
        const py::ssize_t rows = metric_columns.front().second.size();
        for (const auto& [name, column] : metric_columns) {
          if (column.ndim() != 1 || column.size() != rows) {
            refuse("tracks: column '" + name + "' is not a list of " + std::to_string(rows) + " values");
          }
        }
        const TrackingCriterion criterion{max_z_error, allow_invalid};
        py::array_t<bool> out(rows);
        auto result = out.mutable_unchecked<1>();
        for (py::ssize_t i = 0; i < rows; ++i) {
          Metrics metrics;
          std::size_t c = 0;
          for_each_metric(metrics, [&](std::string_view, auto& value) {
            using Value = std::decay_t<decltype(value)>;
            if constexpr (std::is_arithmetic_v<Value>) value = static_cast<Value>(metric_columns[c++].second.at(i));
          });
          result(i) = tracks(metrics, criterion);
        }
        return out;
      },
      py::arg("columns"), py::arg("max_z_error"), py::arg("allow_invalid") = false,
      "The tracking rule of `supercav boundary` per run: `columns` maps every numeric metric to one value per run; "
      "`allow_invalid` counts runs outside the validity envelope too.");

  m.def(
      "tracking_poles",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets) {
        const TrackingLoopPoles poles = tracking_loop_poles(read_scenario(toml_text, file, source, sets).controller.gains);
        py::dict loops;
        loops["depth"] = py::array_t<std::complex<double>>(2, poles.depth.data());
        loops["pitch"] = py::array_t<std::complex<double>>(2, poles.pitch.data());
        return loops;
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"),
      "Poles of the tracking loops, rad/s: {'depth': roots of s^2 + k111 s + k110, 'pitch': roots of "
      "s^2 + k221 s + k220}, each sorted by real part.");

  m.def(
      "resolve_scenario",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets) {
        const Scenario s = read_scenario(toml_text, file, source, sets);
        return py::make_tuple(s.name, scenario_dict(s), to_toml(s), flight_warnings(s));
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"),
      "Parses and validates a scenario; returns (name, nested dict, resolved TOML, its flight warnings).");

  m.def(
      "simulate",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets, std::optional<py::function> controller) {
        const Scenario scenario = read_scenario(toml_text, file, source, sets, ScenarioUse::flown);
        ControllerBuilder python_controller;
        if (controller) {
          // One row per controller sample, the final state's included.
          const auto samples = static_cast<py::ssize_t>(
              std::ceil(scenario.simulation.duration / controller_sample_time(scenario)) + 2.0);
          python_controller = [&controller, samples](const ControllerSetup&) {
            return std::make_unique<PythonController>(*controller, samples);
          };
        }
        ClosedLoop loop(scenario, python_controller);
        SimulationResult result;
        {
          py::gil_scoped_release release;
          result = loop.simulator().run();
        }
        py::dict trajectory;
        for (std::size_t c = 0; c < trajectory_columns.size(); ++c) {
          trajectory[py::str(std::string(trajectory_columns[c]))] = adopt(std::move(result.trajectory.columns[c]));
        }
        std::vector<double> start, end, mode;
        for (const PlaningEpisode& episode : result.planing_episodes) {
          start.push_back(episode.start);
          end.push_back(episode.end);
          mode.push_back(static_cast<double>(episode.mode));
        }
        py::dict episodes;
        episodes["start"] = adopt(std::move(start));
        episodes["end"] = adopt(std::move(end));
        episodes["mode"] = adopt(std::move(mode));
        return py::make_tuple(trajectory, metrics_dict(result.metrics), scenario.name, scenario_dict(scenario),
                              to_toml(scenario), controller ? custom_controller_warnings(scenario) : flight_warnings(scenario),
                              episodes,
                              run_warnings(scenario.name, result.metrics));
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"), py::arg("controller") = py::none(),
      "Runs one scenario, with the scenario's controller or fn(t, x, history); returns (trajectory columns, "
      "metrics, name, scenario dict, resolved TOML, input warnings (a function's run: the duration's only, since "
      "what it reads is its own), planing episodes as start/end/mode columns, "
      "run warnings).");

  m.def(
      "analyze",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets) {
        const Scenario scenario = read_scenario(toml_text, file, source, sets);
        nlohmann::ordered_json typed;
        {
          py::gil_scoped_release release;
          typed = to_typed_json(analyze(scenario, {.planing_chart = true}));
        }
        return py::make_tuple(python_value(typed), analysis_warnings(scenario, override_keys(sets)));
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"),
      "What `supercav analyze --json` prints for the scenario, as dicts and lists with every matrix a 2-D float "
      "array and every eigenvalue list a complex array, and the input warnings of `supercav analyze`.");

  m.def(
      "reference",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets, const py::array_t<double, py::array::c_style | py::array::forcecast>& times) {
        const Scenario scenario = read_scenario(toml_text, file, source, sets);
        const ReferenceTrack track(scenario.maneuver, make_vehicle(scenario.vehicle, scenario.transom_radius).linear.V);
        const auto t = times.unchecked<1>();
        constexpr std::array<double ReferencePoint::*, 7> members = {
            &ReferencePoint::z,     &ReferencePoint::z_dot, &ReferencePoint::z_ddot, &ReferencePoint::z_dddot,
            &ReferencePoint::theta, &ReferencePoint::q,     &ReferencePoint::q_dot};
        constexpr std::array<const char*, 7> names = {"z", "z_dot", "z_ddot", "z_dddot", "theta", "q", "q_dot"};
        std::array<std::vector<double>, 7> columns;
        for (std::vector<double>& column : columns) column.reserve(static_cast<std::size_t>(t.shape(0)));
        for (py::ssize_t i = 0; i < t.shape(0); ++i) {
          const ReferencePoint point = track.at(t(i));
          for (std::size_t c = 0; c < members.size(); ++c) columns[c].push_back(point.*members[c]);
        }
        py::dict out;
        for (std::size_t c = 0; c < columns.size(); ++c) out[names[c]] = adopt(std::move(columns[c]));
        return out;
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"), py::arg("times"),
      "The scenario's reference manoeuvre at `times` (a 1-D float array): z, z_dot, z_ddot, z_dddot, theta, q, "
      "q_dot, each a float array, as the simulator and the paper's controller evaluate it.");

  m.def(
      "bode",
      [](std::optional<std::string> toml_text, std::optional<std::filesystem::path> file, const std::string& source,
         const OverrideTriples& sets) {
        const Scenario scenario = read_scenario(toml_text, file, source, sets);
        BodeColumns columns;
        {
          py::gil_scoped_release release;
          const VehicleAnalysis analysis = analyze(scenario);
          if (!analysis.loop) throw InputError(source, "loop", analysis.loop_reason);
          columns = bode_columns(bode_points(*analysis.loop));
        }
        py::dict out;
        for (std::size_t c = 0; c < columns.columns.size(); ++c) {
          out[py::str(std::string(BodeColumns::names[c]))] = adopt(std::move(columns.columns[c]));
        }
        return py::make_tuple(out, analysis_warnings(scenario, override_keys(sets)));
      },
      py::arg("toml_text"), py::arg("file"), py::arg("source"), py::arg("sets"),
      "The columns of what `supercav analyze --bode FILE` writes, at full precision, as float arrays, and the "
      "input warnings of `supercav analyze`.");

  m.def(
      "sweep_plan",
      [](const std::string& text, const std::string& source, const std::filesystem::path& base_dir,
         const OverrideTriples& sets) {
        const SweepPlan plan = parse_sweep(text, source, base_dir, to_overrides(sets));
        return py::make_tuple(result_columns(plan), run_count(plan), sweep_warnings(plan));
      },
      py::arg("text"), py::arg("source"), py::arg("base_dir"), py::arg("sets"),
      "Parses a sweep file's text; returns (result columns, number of runs, warnings).");

  m.def(
      "run_batch",
      [](const std::string& text, const std::string& source, const std::filesystem::path& base_dir,
         const OverrideTriples& sets, std::size_t first, std::size_t count,
         unsigned threads) {
        const SweepPlan plan = parse_sweep(text, source, base_dir, to_overrides(sets));
        std::vector<SweepRow> rows;
        {
          py::gil_scoped_release release;
          rows = run_batch(plan, first, count, threads);
        }
        py::list out;
        for (const SweepRow& row : rows) {
          py::list cells;
          cells.append(row.run);
          cells.append(row.seed);
          for (const FieldValue& value : row.parameters) cells.append(field_value(value));
          for (const auto& [name, value] : metrics_dict(row.metrics)) cells.append(value);
          out.append(std::move(cells));
        }
        return py::make_tuple(result_columns(plan), out);
      },
      py::arg("text"), py::arg("source"), py::arg("base_dir"), py::arg("sets"), py::arg("first"), py::arg("count"),
      py::arg("threads") = 0,
      "Runs [first, first + count) of a sweep; returns (result columns, rows as lists).");
}
