"""What the report reads: the studies, single runs and boundary searches ``make report`` writes.

    studies/<name>/results.csv, summary.json, sweep.toml   one folder per studies/<name>.toml
    trajectories/<name>/trajectory.csv, scenario.toml       single runs ("cases": paper, high_noise, ...)
    boundaries/<name>.args and .json, or .args and .err     boundary searches; .err when the bracket
                                                            did not bracket (exit code 2)

Every swept value the report compares comes from these files: a study's grid and
seed count from its resolved sweep.toml, its nominal value from that file's
[set] (the scenario the study varies), and the values of the paper's single
cases (high noise, slow noise, the manoeuvre amplitudes) from their scenario.toml.
"""

from __future__ import annotations

import json
import shlex
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from supercav.api import flatten, tracking_poles, tracks


@dataclass
class Boundary:
    """A boundary search: its command-line arguments and either the JSON result or the error line."""

    args: list[str]
    result: dict | None
    error: str | None

    def arg(self, name: str) -> str:
        return self.args[self.args.index(name) + 1]

    @property
    def stable_fraction(self) -> float:
        """Share of a value's seeds that must track for the value to count as stable."""
        return float(self.arg("--stable-fraction"))


@dataclass
class Data:
    """Everything the report reads, loaded once.

    `studies` holds each study's runs, `sweeps` its resolved sweep file ([set],
    [grid], [monte_carlo]; keys dotted), `cases` the resolved scenario of each
    single run (keys dotted), `scenario` the paper scenario (the Monte Carlo
    study's [set]).
    """

    tracking_limit: float
    studies: dict[str, pd.DataFrame] = field(default_factory=dict)
    sweeps: dict[str, dict] = field(default_factory=dict)
    trajectories: dict[str, pd.DataFrame] = field(default_factory=dict)
    cases: dict[str, dict] = field(default_factory=dict)
    boundaries: dict[str, Boundary] = field(default_factory=dict)
    scenario: dict = field(default_factory=dict)
    root: Path = Path(".")

    @classmethod
    def load(cls, root: Path, tracking_limit: float) -> Data:
        data = cls(tracking_limit, root=root)
        for folder in sorted((root / "studies").iterdir()):
            data.studies[folder.name] = pd.read_csv(folder / "results.csv")
            with open(folder / "sweep.toml", "rb") as f:
                data.sweeps[folder.name] = tomllib.load(f)
        for folder in sorted((root / "trajectories").iterdir()):
            data.trajectories[folder.name] = pd.read_csv(folder / "trajectory.csv")
            with open(folder / "scenario.toml", "rb") as f:
                data.cases[folder.name] = dict(flatten(tomllib.load(f)))
        for args_file in sorted((root / "boundaries").glob("*.args")):
            json_file, err_file = args_file.with_suffix(".json"), args_file.with_suffix(".err")
            result = json.loads(json_file.read_text()) if json_file.stat().st_size else None
            error = err_file.read_text().strip() if result is None else None
            data.boundaries[args_file.stem] = Boundary(shlex.split(args_file.read_text()), result, error)
        data.scenario = data.sweeps["monte_carlo"]["set"]
        return data

    # ---- the sweep files ----

    def grid(self, study: str, key: str) -> list:
        """The values of `key` in the study's grid, sorted."""
        axes = self.sweeps[study].get("grid", {})
        if key not in axes:
            raise KeyError(f"studies/{study}: {key} is not in the sweep's [grid]")
        return sorted(axes[key])

    def nominal(self, study: str, key: str) -> float:
        """The value of `key` in the scenario the study varies (its [set]), which must be in its grid."""
        value = self.sweeps[study]["set"][key]
        if value not in self.grid(study, key):
            raise KeyError(f"studies/{study}: the grid of {key} lacks the scenario's own value {value}")
        return value

    def nearest(self, study: str, key: str, wanted: float) -> float:
        """The grid value of `key` nearest to `wanted` (the smaller one on a tie)."""
        return min(self.grid(study, key), key=lambda v: (abs(v - wanted), v))

    def seeds(self, study: str) -> int:
        """Runs per grid point: the sweep's Monte Carlo repetitions."""
        return int(self.sweeps[study].get("monte_carlo", {}).get("runs", 1))

    def case(self, name: str, key: str):
        """`key` in the resolved scenario of the single run `name` (trajectories/<name>)."""
        return self.cases[name][key]

    # ---- the runs ----

    def tracks(self, frame: pd.DataFrame) -> pd.Series:
        """The report's tracking criterion: the engine's, as `supercav boundary` applies it (a run
        that left the model's validity envelope does not track, whatever its error)."""
        return pd.Series(tracks(frame, self.tracking_limit), index=frame.index)

    def valid_runs(self, study: str) -> str:
        """How many runs of `study` stayed inside the validity envelope, e.g. '80 of 100'."""
        frame = self.studies[study]
        return f"{int(frame['valid'].sum())} of {len(frame)}"

    def median(self, study: str, key: str, value: float, metric: str, where: dict | None = None) -> float:
        """Median of `metric` over the runs of `study` with `key` == `value` (and the `where` columns)."""
        frame = self.at(study, key, value, where)
        return float(frame[metric].median())

    def medians(self, study: str, key: str, values, metric: str, where: dict | None = None) -> list[float]:
        """`median` at each of `values`."""
        return [self.median(study, key, value, metric, where) for value in values]

    def tracking_share(self, study: str, key: str, value: float, where: dict | None = None) -> float:
        """Share of those runs that track."""
        return float(self.tracks(self.at(study, key, value, where)).mean())

    def at(self, study: str, key: str, value: float, where: dict | None = None) -> pd.DataFrame:
        """The runs of `study` with `key` == `value` and the `where` columns; KeyError when there are none."""
        frame = self.studies[study]
        mask = frame[key] == value
        for column, wanted in (where or {}).items():
            mask &= frame[column] == wanted
        if not mask.any():
            raise KeyError(f"{study}: no runs with {key} = {value} {where or ''}")
        return frame[mask]


def poles_text(scenario: dict) -> str:
    """The engine's tracking poles of the scenario (dotted keys), e.g. '-200 (depth) and -300 (pitch) rad/s'."""
    loops = tracking_poles(**scenario)
    text = {loop: " / ".join(sorted({f"{r.real:.0f}" if abs(r.imag) < 1e-6 else f"{r:.0f}" for r in roots}))
            for loop, roots in loops.items()}
    return f"{text['depth']} (depth) and {text['pitch']} (pitch) rad/s"
