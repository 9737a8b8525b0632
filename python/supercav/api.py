"""Scenarios and single runs: the Python face of ``supercav simulate``."""

from __future__ import annotations

import json
import math
import re
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from numbers import Integral, Real
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from . import _supercav


def scenario_keys() -> list[str]:
    """Every scenario key, dotted as in ``--set`` and in file order."""
    return _supercav.scenario_keys()


def flatten(mapping: Mapping, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """Dotted keys of a nested mapping: {"a": {"b": 1}, "c.d": 2} -> a.b, c.d."""
    for key, value in mapping.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from flatten(value, dotted + ".")
        else:
            yield dotted, value


def _dotted_items(mapping: Mapping, source: str) -> list[tuple[str, Any]]:
    """flatten(mapping), refusing a key that a nested and a dotted spelling both
    give ({"actuator": {"bandwidth": 150}, "actuator.bandwidth": 300}): which
    one should fly is not for the order of a dict to decide."""
    items = list(flatten(mapping))
    seen = set()
    for key, _ in items:
        if key in seen:
            raise _supercav.InputError(f"{source}: {key}: is given twice (a nested and a dotted spelling name the "
                                       "same key)")
        seen.add(key)
    return items


# DEL and lone surrogates, which JSON leaves bare when it keeps characters as themselves.
_UNSPELLED = re.compile("[\x7f\ud800-\udfff]")


def toml_string(text: str) -> str:
    """`text` as a TOML basic string. JSON's escapes are TOML's, but a character
    beyond U+FFFF stays itself (JSON's ASCII form spells it as two surrogates,
    which TOML refuses); DEL and a lone surrogate are escaped, so that the
    engine refuses them with a message instead of the text failing to reach it."""
    return _UNSPELLED.sub(lambda m: f"\\u{ord(m.group()):04x}", json.dumps(text, ensure_ascii=False))


def toml_key(dotted: str) -> str:
    """A dotted key path as TOML, each part quoted."""
    return ".".join(toml_string(part) for part in dotted.split("."))


def toml_literal(value: Any) -> str:
    """A Python scalar as a TOML value, for the engine's own type checks."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, Integral):
        return str(int(value))
    if isinstance(value, Real):
        number = float(value)
        if math.isnan(number):
            return "nan"
        if math.isinf(number):
            return "inf" if number > 0 else "-inf"
        return repr(number)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_literal(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{toml_string(str(k))} = {toml_literal(v)}" for k, v in value.items()) + " }"
    return toml_string(str(value))


def toml_document(mapping: Mapping, source: str) -> str:
    """A nested mapping of scalars as a TOML document (sections from the dots);
    `source` names the mapping in the message for a key given twice."""
    top, sections = [], {}
    for key, value in _dotted_items(mapping, source):
        if value is None:  # unset, as resolve_scenario gives it: the base's value
            continue
        section, _, leaf = key.rpartition(".")
        line = f"{toml_string(leaf)} = {toml_literal(value)}"
        (sections.setdefault(section, []) if section else top).append(line)
    parts = top + [f"\n[{toml_key(section)}]\n" + "\n".join(lines) for section, lines in sections.items()]
    return "\n".join(parts) + "\n"


def _overrides(overrides: Mapping, function: str) -> list[tuple[str, str, str]]:
    """(key, TOML literal, source) for the engine; messages name the keyword
    arguments of `function` ("simulate": "supercav.simulate keyword argument")."""
    source = f"supercav.{function} keyword argument"
    pairs = _dotted_items(overrides, source)
    for key, value in pairs:
        if value is None:
            raise _supercav.InputError(f"{source}: {key}: None cannot be set; leave the key out to keep the base's value")
        if callable(value):
            raise TypeError(f"{source}: {key}: a function is not a scenario value (a Python controller is "
                            "supercav.simulate's controller argument)")
    return [(key, toml_literal(value), source) for key, value in pairs]


def _source(scenario, function: str) -> tuple[str | None, str | None, str]:
    """(toml_text, file, source name) for a path, a mapping or None; a mapping's
    messages name it as `function`'s scenario dict."""
    if scenario is None:
        return None, None, "<paper scenario>"
    if isinstance(scenario, Mapping):
        source = f"supercav.{function} scenario dict"
        return toml_document(scenario, source), None, source
    if not isinstance(scenario, (str, PathLike)):
        raise TypeError(f"supercav.{function}: scenario must be a TOML file's path, a dict or None, "
                        f"not {type(scenario).__name__}")
    return None, str(Path(scenario)), str(scenario)


def resolve_scenario(scenario=None, **overrides) -> dict:
    """The validated scenario as a nested dict of every key (None: unset).

    `scenario` is a TOML path, a nested dict like a scenario file or None for
    the paper scenario. Files and dicts start from their ``base`` ("paper", the
    default; "defaults" for the model's defaults; or a scenario file), so
    ``simulate({"cavity": {"noise": {"amplitude": 0.2}}})`` and
    ``simulate(cavity={"noise": {"amplitude": 0.2}})`` are the same run. `overrides` use
    the ``--set`` keys, dotted (``**{"vehicle.V": 70}``) or nested
    (``vehicle={"V": 70}``). A dict's ``name`` names the run (else it is its
    base's, "paper"); the dict returned holds the keys only, not the name. In
    a scenario dict ``None`` leaves a key as the base has it (what
    resolve_scenario gives back for an unset key), so a resolved scenario
    runs again with the same numbers; as an override ``None`` is refused, since
    nothing can unset a key the base sets. Raises ValueError for bad input, naming the
    argument: ``supercav.simulate keyword argument: actuator.bandwith: unknown
    key; did you mean actuator.bandwidth?``.
    """
    text, file, source = _source(scenario, "resolve_scenario")
    _name, resolved, _toml, input_warnings = _supercav.resolve_scenario(text, file, source,
                                                                        _overrides(overrides, "resolve_scenario"))
    _warn(input_warnings)
    return resolved


class RunWarning(UserWarning):
    """A run left the model's validity envelope or diverged (the warnings of
    ``supercav simulate``); ``warnings.simplefilter("ignore", supercav.RunWarning)``
    silences them in loops that read the metrics themselves."""


def _warn(messages: list[str], category: type[Warning] = UserWarning) -> None:
    """The engine's warnings (an actuator bandwidth that reads as Hz, say) as `category`."""
    for message in messages:
        warnings.warn(message, category, stacklevel=3)


#: One planing episode per row, as in planing_episodes.csv: start and end (s), mode (1 bottom, 2 top wall).
EPISODE_DTYPE = np.dtype([("start", np.float64), ("end", np.float64), ("mode", np.int8)])


def planing_episode_array(columns: Mapping) -> np.ndarray:
    """Columns start, end, mode as one structured array of EPISODE_DTYPE."""
    episodes = np.empty(len(columns["start"]), dtype=EPISODE_DTYPE)
    for name in EPISODE_DTYPE.names:
        episodes[name] = columns[name]
    return episodes


@dataclass(frozen=True)
class Result:
    """One run: trajectory columns (numpy arrays, as in trajectory.csv), the
    metrics of metrics.json, the resolved scenario (dict and TOML text) and the
    planing episodes recorded from every step (a structured array with fields
    start, end, mode; ``pd.DataFrame(run.planing_episodes)`` gives a table).
    `controller` names what flew: the scenario's ``controller.type``, or
    "python: <function>" when a Python function did (the scenario's
    ``[controller]`` is then only what it configures, and its TOML text says so)."""

    trajectory: dict[str, np.ndarray]
    metrics: dict[str, Any]
    name: str
    scenario: dict[str, Any]
    scenario_toml: str
    planing_episodes: np.ndarray
    controller: str = ""

    def to_dataframe(self):
        """The trajectory as a pandas DataFrame (one copy)."""
        import pandas as pd

        return pd.DataFrame(self.trajectory)

    def export_tree(self) -> dict:
        """The run as the tree of ``supercav simulate --format mat|hdf5``: name,
        controller (the type that flew, or "python: <function>"), trajectory (columns), planing_episodes (columns start, end, mode), metrics (diverged_at NaN for a run that did not
        diverge, invalid_at NaN for a valid one), scenario (nested, unset keys absent), scenario_toml, units of
        every column and metric, supercav_version."""
        from .quantities import all_quantities

        def kept(tree):
            """Without unset keys, and without sections left empty (as the engine writes it)."""
            pruned = {k: kept(v) if isinstance(v, Mapping) else v for k, v in tree.items() if v is not None}
            return {k: v for k, v in pruned.items() if v != {}}

        metrics = {k: math.nan if v is None else v for k, v in self.metrics.items()}
        units = {"trajectory": {}, "metrics": {}}
        for q in all_quantities():
            if q.kind in ("column", "metric"):
                units["trajectory" if q.kind == "column" else "metrics"][q.name] = q.unit
        episodes = {name: self.planing_episodes[name].astype(np.float64) for name in EPISODE_DTYPE.names}
        return {"name": self.name, "controller": self.controller, "trajectory": dict(self.trajectory),
                "planing_episodes": episodes,
                "metrics": metrics,
                "scenario": kept(self.scenario), "scenario_toml": self.scenario_toml, "units": units,
                "supercav_version": _supercav.version()}

    def to_mat(self, path: str | PathLike) -> Path:
        """Writes the run as a MATLAB/Octave .mat file (level 5, scipy.io.savemat)
        with the tree of `export_tree`, every vector a column (n x 1, 0 x 1 when
        empty) as the engine writes it; returns the path. In MATLAB:
        ``r = load("run.mat"); plot(r.trajectory.t, r.trajectory.z)``."""
        from scipy.io import savemat

        tree = self.export_tree()
        tree["metrics"] = {k: np.bool_(v) if isinstance(v, bool) else v for k, v in tree["metrics"].items()}
        # savemat writes an empty vector as 0x0; the engine writes every vector n x 1, so a run without
        # planing has 0x1 episode columns.
        tree["planing_episodes"] = {k: v.reshape(-1, 1) for k, v in tree["planing_episodes"].items()}
        # As named: savemat would otherwise append .mat to a path it cannot open.
        savemat(path, tree, oned_as="column", appendmat=False)
        return Path(path)

    def to_hdf5(self, path: str | PathLike) -> Path:
        """Writes the run as an HDF5 file (h5py) with the tree of `export_tree`:
        groups for the mappings, datasets for the values; returns the path."""
        import h5py

        def write(group, tree):
            for key, value in tree.items():
                if isinstance(value, Mapping):
                    write(group.create_group(key, track_order=True), value)
                else:
                    group[key] = value

        # Groups list their members in the order written, as in the engine's
        # files; the top level, as there, in name order.
        with h5py.File(path, "w") as file:
            write(file, self.export_tree())
        return Path(path)


def simulate(scenario=None, controller=None, **overrides) -> Result:
    """Runs one closed-loop simulation, like ``supercav simulate``.

    Arguments as in `resolve_scenario`. The C++ run releases the GIL, so
    threads can simulate in parallel. A diverged run is a result
    (``metrics["diverged"]``), not an exception.

    `controller` replaces the scenario's controller with a Python function
    ``fn(t, x, history) -> (delta_f, delta_c)`` (rad), called at every
    controller sample (``controller.sample_time``, default ``simulation.dt``)
    and held in between. ``x`` is the measurement ``[z, theta, w, q, delta_f,
    delta_c]`` (plant state and actuator positions, SI units); ``history`` is a
    read-only array of the earlier samples, one row ``[t, z, theta, w, q,
    delta_f, delta_c]`` each, for delay-aware designs; `reference` gives the
    manoeuvre to track. The plant applies the
    scenario's actuator limits. An exception raised by ``fn`` stops the run and
    reaches the caller unchanged; anything but two real numbers in a row (a
    pair of booleans, a 2x1 column) raises TypeError, a deflection that is not
    finite ValueError. A dict `controller` overrides the ``[controller]`` section
    instead, like the other sections (``controller={"type": "receding_horizon"}``).

    A run that leaves the validity envelope or diverges warns (RunWarning).
    """
    if isinstance(controller, Mapping):
        overrides = {**overrides, "controller": controller}
        controller = None
    elif controller is not None and not callable(controller):
        raise TypeError("supercav.simulate: controller must be a function fn(t, x, history) -> (delta_f, delta_c) "
                        f"or a dict of [controller] keys such as {{\"type\": \"receding_horizon\"}}, "
                        f"not {type(controller).__name__}")
    text, file, source = _source(scenario, "simulate")
    trajectory, metrics, name, resolved, resolved_toml, input_warnings, episodes, run_warnings = _supercav.simulate(
        text, file, source, _overrides(overrides, "simulate"), controller)
    _warn(input_warnings)
    _warn(run_warnings, RunWarning)
    flown = resolved["controller"]["type"]
    if controller is not None:
        function = getattr(controller, "__qualname__", type(controller).__name__)
        flown = f"python: {function}"
        resolved_toml = (f"# The Python function {function} flew this run, not the [controller] "
                         "below: that is what the scenario configures.\n" + resolved_toml)
    return Result(trajectory, metrics, name, resolved, resolved_toml, planing_episode_array(episodes), flown)


def tracks(runs, max_z_error: float = _supercav.default_tracking_limit, allow_invalid: bool = False) -> np.ndarray:
    """The engine's tracking criterion (that of ``supercav boundary``), one bool per run.

    `runs` maps metric names to one value per run: a results DataFrame of
    ``sweep``, or a single run's ``metrics`` dict; or it is a `Result`, or a
    list of Results or of metrics dicts. Every numeric metric must be there;
    other columns are ignored. A run tracks when it did not diverge,
    max |z - z_ref| < `max_z_error` (m) and it stayed inside the validity
    envelope (unless `allow_invalid`). Raises InputError for a missing metric
    or a `max_z_error` that is not a finite number > 0, TypeError for a wrong type.
    """
    if isinstance(max_z_error, bool) or not isinstance(max_z_error, Real):
        raise TypeError(f"tracks: max_z_error must be a number of metres, not {type(max_z_error).__name__}")
    if not isinstance(allow_invalid, (bool, np.bool_)):
        raise TypeError(f"tracks: allow_invalid must be True or False, not {allow_invalid!r}")
    try:
        max_z_error = float(max_z_error)
    except OverflowError:
        max_z_error = math.inf  # refused with the others below
    if isinstance(runs, Result):
        runs = runs.metrics
    elif isinstance(runs, (list, tuple)):
        metrics = [run.metrics if isinstance(run, Result) else run for run in runs]
        if not all(isinstance(m, Mapping) for m in metrics):
            raise TypeError("tracks: runs must be metrics (a dict or DataFrame), a Result, or a list of them")
        if not metrics:
            return np.zeros(0, dtype=bool)
        names = set().union(*metrics)
        for i, m in enumerate(metrics):
            if missing := sorted(names - m.keys()):
                raise _supercav.InputError(f"tracks: run {i} has no metric {missing[0]!r}")
        # None only for the time of an event that did not happen (metrics dicts spell it so).
        runs = {name: [math.nan if m[name] is None else m[name] for m in metrics] for name in names}
    elif not hasattr(runs, "keys"):
        raise TypeError(f"tracks: runs must be metrics (a dict or DataFrame), a Result, or a list of them, "
                        f"not {type(runs).__name__}")
    columns = {name: np.atleast_1d(np.asarray(runs[name])) for name in runs.keys()}
    return _supercav.tracks(columns, max_z_error, allow_invalid)


def tracking_poles(scenario=None, **overrides) -> dict[str, np.ndarray]:
    """Poles (rad/s, complex) of the tracking loops from the scenario's gains:
    {"depth": roots of s^2 + k111 s + k110, "pitch": roots of s^2 + k221 s + k220},
    each pair sorted by real part. Arguments as in `resolve_scenario`."""
    text, file, source = _source(scenario, "tracking_poles")
    return _supercav.tracking_poles(text, file, source, _overrides(overrides, "tracking_poles"))


def reference(t, scenario=None, **overrides) -> dict:
    """The reference manoeuvre of the scenario at time `t` (s, a number or a 1-D
    array), as the simulator records it and the paper's controller tracks it:
    ``z``, ``z_dot``, ``z_ddot``, ``z_dddot`` (m and its derivatives) and
    ``theta``, ``q``, ``q_dot`` (rad and its derivatives), floats for a number
    and float arrays for an array. Each call resolves the scenario (about
    0.2 ms), so a tracking law evaluates it once on the sample times::

        dt = 1e-4  # the scenario's controller sample time
        r = supercav.reference(np.arange(40001) * dt)

        def law(t, x, history):
            k = round(t / dt)
            z_error = x[0] - r["z"][k]
            ...

    Arguments after `t` as in `resolve_scenario`.
    """
    given = np.asarray(t)
    if given.dtype.kind not in "iuf" or given.ndim > 1 or not np.all(np.isfinite(given)):
        raise _supercav.InputError(f"supercav.reference: t must be a finite time in s or a 1-D array of them, not {t!r}")
    times = given.astype(float)
    text, file, source = _source(scenario, "reference")
    columns = _supercav.reference(text, file, source, _overrides(overrides, "reference"), np.atleast_1d(times))
    return {name: float(values[0]) for name, values in columns.items()} if times.ndim == 0 else columns


def analyze(scenario=None, **overrides) -> dict:
    """The controllability analysis of ``supercav analyze --json`` as a dict.

    Arguments as in `resolve_scenario` (``**{"discrete.T": 0.01}`` changes the
    sample time of the discrete system). The engine hands over every matrix as a
    2-D float array and every eigenvalue list as a complex array, bit for bit
    (the JSON spells them as lists of rows and [re, im] pairs); a step that is
    undefined for this vehicle is None. Warns (UserWarning) as ``supercav
    analyze`` does, also for an override the analysis does not read
    (``maneuver.amplitude``, say).
    """
    text, file, source = _source(scenario, "analyze")
    analysis, input_warnings = _supercav.analyze(text, file, source, _overrides(overrides, "analyze"))
    _warn(input_warnings)
    return analysis


def bode(scenario=None, **overrides) -> dict[str, np.ndarray]:
    """The broken-loop frequency responses of ``supercav analyze --bode``.

    Arguments as in `resolve_scenario`. Columns: ``frequency_rad_s`` and, for
    ``fin`` and ``cavitator`` (each broken at its actuator input, the other
    closed), ``*_magnitude_db`` and ``*_phase_deg`` (unwrapped), as float
    arrays at full precision (the file has 9 significant digits). Warns as
    `analyze` does.
    """
    text, file, source = _source(scenario, "bode")
    columns, input_warnings = _supercav.bode(text, file, source, _overrides(overrides, "bode"))
    _warn(input_warnings)
    return columns


