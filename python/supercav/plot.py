"""Figures of single runs, in the manner of the paper's Figs. 5 and 6.

Every function takes a run: a ``supercav.Result``, a ``RunFolder`` read from
what ``supercav simulate`` wrote, or any mapping from the trajectory.csv column
names to arrays (a dict or a pandas DataFrame), and returns a matplotlib Figure.

    python3 -m supercav.plot FOLDER [--format png|pdf|svg] [--dpi N]

draws the run written by ``supercav simulate`` into that folder. Axis labels
come from the engine's table of symbols and units (``supercav.quantities``).

The figures of studies are here too: ``metric_panels`` (metrics against a
swept key), ``trajectory_overlay`` (several runs, as the paper's Fig. 9),
``metric_distributions`` (a Monte Carlo) and ``boundary_evaluations`` (a
``supercav boundary --json`` search).
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from . import _supercav
from .api import EPISODE_DTYPE, flatten
from .quantities import axis_label

PLANING_COLOURS = {1: ("tab:red", "bottom planing"), 2: ("tab:purple", "top planing")}
# The metadata entries each backend would write with the time or the software
# version, by the formats figures are saved in; leaving them out makes the same
# data give the same bytes.
_UNSTAMPED = {"png": {"Software": None}, "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
              "svg": {"Creator": None, "Date": None}}
FORMATS = tuple(_UNSTAMPED)
#: Share of the valid data's range added above and below it when a diverged run's axes are scaled.
_MARGIN = 0.1


@dataclass
class RunFolder:
    """A run as ``supercav simulate`` leaves it on disk: trajectory columns, the
    metrics and the resolved scenario (nested dict), with the planing episodes
    when the folder has them."""

    trajectory: dict[str, np.ndarray]
    metrics: dict[str, Any] = field(default_factory=dict)
    scenario: dict[str, Any] = field(default_factory=dict)
    name: str = ""
    planing_episodes: np.ndarray | None = None

    @classmethod
    def read(cls, folder: str | Path) -> RunFolder:
        folder = Path(folder)
        metrics_file, scenario_file = folder / "metrics.json", folder / "scenario.toml"
        metrics = json.loads(metrics_file.read_text()) if metrics_file.is_file() else {}
        scenario, name = {}, folder.name
        if scenario_file.is_file():
            text = scenario_file.read_text()
            scenario = tomllib.loads(text)
            name = scenario.pop("name", name)
        episodes_file = folder / "planing_episodes.csv"
        episodes = read_planing_episodes(episodes_file) if episodes_file.is_file() else None
        return cls(read_trajectory(folder / "trajectory.csv"), metrics, scenario, name, episodes)


def read_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a trajectory.csv file as float arrays, keyed by header name."""
    table = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    return {name: np.atleast_1d(np.asarray(table[name], dtype=float)) for name in table.dtype.names}


def read_planing_episodes(path: str | Path) -> np.ndarray:
    """planing_episodes.csv as a structured array (fields start, end, mode)."""
    lines = Path(path).read_text().splitlines()[1:]
    return np.array([tuple(float(x) for x in line.split(",")) for line in lines], dtype=EPISODE_DTYPE)


def _columns(run):
    """The trajectory mapping of a Result or RunFolder, or the mapping itself."""
    return getattr(run, "trajectory", run)


def planing_spans(run) -> list[tuple[float, float, int]]:
    """(start, end, mode) of every planing episode, s. Exact times when the run
    recorded its episodes; otherwise from the trajectory rows, each row standing
    for the time until the next one, so that one-row episodes keep a width."""
    episodes = getattr(run, "planing_episodes", None)
    if episodes is not None:
        return [(float(s), float(e), int(m)) for s, e, m in zip(episodes["start"], episodes["end"], episodes["mode"])]
    trajectory = _columns(run)
    t, mode = np.asarray(trajectory["t"], dtype=float), np.asarray(trajectory["mode"])
    spans = []
    for value in PLANING_COLOURS:
        inside = np.concatenate(([False], mode == value, [False]))
        edges = np.flatnonzero(np.diff(inside.astype(int)))
        for start, stop in zip(edges[::2], edges[1::2]):
            spans.append((float(t[start]), float(t[min(stop, len(t) - 1)]), value))
    return sorted(spans)


def _shade_planing(ax, spans: list[tuple[float, float, int]]) -> None:
    """Marks the time spans spent in each planing mode (one legend entry per mode)."""
    labelled = set()
    for start, end, mode in spans:
        colour, label = PLANING_COLOURS[mode]
        ax.axvspan(start, end, color=colour, alpha=0.15, lw=0, label=None if mode in labelled else label)
        labelled.add(mode)


def _metrics(run) -> dict:
    return getattr(run, "metrics", None) or {}


def _scenario(run) -> dict:
    return getattr(run, "scenario", None) or {}


def _setting(run, key: str):
    """A dotted key of the run's scenario, or None when unset or unknown."""
    return dict(flatten(_scenario(run))).get(key)


def valid_until(run) -> float | None:
    """For a diverged run, the last time its record is still physical, s: before
    |z - z_ref| reaches the engine's tracking limit and before an actual
    deflection passes a quarter turn (pi/2 rad). The axes are scaled to the data
    before it, so they show the vehicle leaving its track. (A commanded
    deflection runs away earlier, while the vehicle is still on track; it is
    not what is lost.) None for a run that did not diverge."""
    if not _metrics(run).get("diverged"):
        return None
    trajectory = _columns(run)
    t = np.asarray(trajectory["t"], dtype=float)
    error = np.abs(np.asarray(trajectory["z"]) - np.asarray(trajectory["z_ref"]))
    fine = error < _supercav.default_tracking_limit
    for name in ("delta_f", "delta_c"):
        fine &= np.abs(np.asarray(trajectory[name])) <= np.pi / 2
    lost = np.flatnonzero(~fine)
    return float(t[max(lost[0] - 1, 0)]) if lost.size else float(t[-1])


def _scale_to_valid(ax, t: np.ndarray, curves: list[np.ndarray], until: float | None) -> None:
    """Limits the y axis to the curves before `until`, so that the blow-up of a
    diverged run does not dwarf everything before it. A curve that is flat
    there has nothing to dwarf: its axis keeps matplotlib's own range."""
    if until is None:
        return
    keep = t <= until
    values = np.concatenate([np.asarray(c)[keep] for c in curves])
    values = values[np.isfinite(values)]
    if values.size == 0 or values.min() == values.max():
        return
    low, high = values.min(), values.max()
    pad = _MARGIN * (high - low)
    ax.set_ylim(low - pad, high + pad)


def _mark_events(axes, run) -> None:
    """A vertical line where the run left the validity envelope and where it diverged."""
    metrics = _metrics(run)
    events = []
    if not metrics.get("valid", True):
        events.append((metrics["invalid_at"], "-.", f"leaves the validity envelope at {metrics['invalid_at']:.3f} s"))
    if metrics.get("diverged"):
        events.append((metrics["diverged_at"], ":", f"diverged at {metrics['diverged_at']:.3f} s"))
    for at, style, label in events:
        for n, ax in enumerate(axes):
            ax.axvline(at, color="black", lw=1.0, ls=style, label=label if n == 0 else None)


# Characters of a title line that fit the figures' 8 inches at the title's size.
_TITLE_WIDTH = 95


def figure_title(run, what: str) -> str:
    """'what: name' (and who flew it, for a Python function's run) and, on the
    lines below, the keys that differ from the paper scenario, wrapped to the
    figure's width."""
    name = getattr(run, "name", "") or ""
    title = f"{what}: {name}" if name else what
    # A Python function's run must not read as the scenario's controller.
    flown = getattr(run, "controller", "") or ""
    if flown.startswith("python: "):
        title += f" (flown by {flown})"
    scenario = _scenario(run)
    if scenario:
        paper = dict(flatten(_paper_scenario()))
        changed = [f"{key} = {value:g}" if isinstance(value, float) else f"{key} = {value}"
                   for key, value in flatten(scenario) if key in paper and paper[key] != value]
        lines = []
        for item in changed:  # whole "key = value" items, never split
            if lines and len(lines[-1]) + 2 + len(item) <= _TITLE_WIDTH:
                lines[-1] += ", " + item
            else:
                lines.append(item)
        title += "".join("\n" + line for line in lines)
    return title


def _paper_scenario() -> dict:
    return _supercav.resolve_scenario(None, None, "<paper scenario>", [])[1]


def trajectory_figure(run) -> plt.Figure:
    """Height against its reference, the tracking error z - z_ref and the
    immersion depth, planing episodes shaded, where the run left the validity envelope or diverged marked."""
    trajectory = _columns(run)
    t = np.asarray(trajectory["t"], dtype=float)
    z, z_ref = np.asarray(trajectory["z"]), np.asarray(trajectory["z_ref"])
    until = valid_until(run)
    spans = planing_spans(run)
    fig, (height, error, immersion) = plt.subplots(3, 1, sharex=True, figsize=(8, 7), height_ratios=(2, 1, 1))
    height.plot(t, -z_ref, "k--", lw=1, label="reference $-z_{ref}$")
    height.plot(t, -z, "tab:blue", lw=1.5, label="height $-z$")
    height.set_ylabel("height $-z$ [m]")
    _scale_to_valid(height, t, [-z, -z_ref], until)
    error_mm = 1e3 * (z - z_ref)
    error.plot(t, error_mm, "tab:blue", lw=1)
    error.axhline(0.0, color="0.5", lw=0.6)
    error.set_ylabel("tracking error\n$z - z_{ref}$ [mm]")
    _scale_to_valid(error, t, [error_mm], until)
    immersion_mm = 1e3 * np.asarray(trajectory["immersion"])
    immersion.plot(t, immersion_mm, "tab:red", lw=1)
    immersion.set_ylabel(axis_label("immersion", unit="mm"))
    _scale_to_valid(immersion, t, [immersion_mm], until)
    immersion.set_xlabel(axis_label("t"))
    for ax in (height, error, immersion):
        _shade_planing(ax, spans)
        ax.grid(alpha=0.3)
    _mark_events((height, error, immersion), run)
    height.legend(loc="upper right", fontsize="small")
    fig.suptitle(figure_title(run, "Trajectory and planing"), fontsize="medium")
    fig.tight_layout()
    return fig


def deflection_limit(run, channel: str) -> float | None:
    """The deflection limit of 'fin' or 'cavitator', rad: the channel's own key
    when the scenario has one, else actuator.max_deflection; None without a limit."""
    own = _setting(run, f"actuator.{channel}.max_deflection")
    return own if own is not None else _setting(run, "actuator.max_deflection")


def controls_figure(run) -> plt.Figure:
    """Fin and cavitator deflections (actual and commanded) with their limits,
    and the pitch rate; planing shaded, where the run left the validity envelope or diverged marked."""
    trajectory = _columns(run)
    t = np.asarray(trajectory["t"], dtype=float)
    until = valid_until(run)
    spans = planing_spans(run)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    for ax, name, channel in zip(axes[:2], ("delta_f", "delta_c"), ("fin", "cavitator")):
        commanded, actual = np.asarray(trajectory[f"{name}_cmd"]), np.asarray(trajectory[name])
        ax.plot(t, commanded, color="0.6", lw=0.8, label="commanded")
        ax.plot(t, actual, "tab:blue", lw=1.2, label="actual")
        # A command beyond a quarter turn leaves the axes at its top or bottom.
        curves = [np.clip(commanded, -np.pi / 2, np.pi / 2), actual]
        limit = deflection_limit(run, channel)
        if limit is not None:
            for sign in (1, -1):
                ax.axhline(sign * limit, color="tab:orange", lw=1, ls="--",
                           label=f"limit $\\pm${limit:g} rad" if sign > 0 else None)
            curves += [np.full_like(t, limit), np.full_like(t, -limit)]  # keep the limit lines in view
        ax.set_ylabel(axis_label(name))
        _scale_to_valid(ax, t, curves, until)
        ax.legend(loc="upper right", fontsize="small")
    q = np.asarray(trajectory["q"])
    axes[2].plot(t, q, "tab:green", lw=1.2)
    axes[2].set_ylabel(axis_label("q"))
    _scale_to_valid(axes[2], t, [q], until)
    axes[2].set_xlabel(axis_label("t"))
    for ax in axes:
        _shade_planing(ax, spans)
        ax.grid(alpha=0.3)
    _mark_events(axes, run)
    fig.suptitle(figure_title(run, "Control deflections and pitch rate"), fontsize="medium")
    fig.tight_layout()
    return fig


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 200) -> Path:
    """Saves to a file in one of ``FORMATS``, read from its suffix in either
    case (x.PNG is a PNG), without metadata, so the same data give the same
    bytes; closes the figure and returns the path. Raises InputError for
    another suffix before writing anything, and leaves the figure open, to be
    saved under another name."""
    path = Path(path)
    format = path.suffix[1:].lower()
    if format not in FORMATS:
        suffixes = ", ".join(f".{name}" for name in FORMATS[:-1]) + f" or .{FORMATS[-1]}"
        raise _supercav.InputError(f"save_figure: {path}: the name must end in {suffixes} (the format is read "
                                   "from it)")
    fig.savefig(path, format=format, dpi=dpi, metadata=_UNSTAMPED[format])
    plt.close(fig)
    return path


def save_run_figures(run, folder: str | Path, format: str = "png", dpi: int = 200) -> list[Path]:
    """Writes trajectory.FORMAT and controls.FORMAT into `folder`; returns their paths."""
    if format.lower() not in FORMATS:
        raise ValueError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
    folder = Path(folder)
    return [save_figure(make(run), folder / f"{name}.{format}", dpi)
            for name, make in (("trajectory", trajectory_figure), ("controls", controls_figure))]


def bode(response) -> plt.Figure:
    """Magnitude and phase of both broken loops against frequency.

    ``response`` is what ``supercav.bode`` returns or the path of a CSV written
    by ``supercav analyze --bode FILE``. The dotted lines mark 0 dB and -180 deg,
    where the gain and phase margins are read.
    """
    if isinstance(response, (str, Path)):
        header, *rows = Path(response).read_text().strip().splitlines()
        data = np.array([[float(v) for v in row.split(",")] for row in rows])
        response = {name: data[:, i] for i, name in enumerate(header.split(","))}
    w = response["frequency_rad_s"]
    fig, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for name, label in (("fin", "fin broken"), ("cavitator", "cavitator broken")):
        mag.semilogx(w, response[f"{name}_magnitude_db"], label=label)
        phase.semilogx(w, response[f"{name}_phase_deg"], label=label)
    mag.axhline(0.0, color="grey", linestyle=":")
    for level in (-180.0, 180.0):
        phase.axhline(level, color="grey", linestyle=":")
    mag.set_ylabel("|L| (dB)")
    phase.set_ylabel("arg L (deg)")
    phase.set_xlabel("frequency (rad/s)")
    mag.legend()
    mag.set_title("Loop broken at one actuator input, the other closed")
    fig.tight_layout()
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python3 -m supercav.plot",
        description="Draws trajectory and controls figures of a run written by `supercav simulate`.")
    parser.add_argument("folder", type=Path, help="run folder with trajectory.csv (and metrics.json, scenario.toml)")
    parser.add_argument("--format", choices=FORMATS, default="png", help="image format (default: png)")
    parser.add_argument("--dpi", type=int, default=200, help="resolution of raster formats (default: 200)")
    args = parser.parse_args(argv)
    csv = args.folder / "trajectory.csv"
    if not args.folder.is_dir():
        what = ("is a file; this command takes a run folder, as supercav simulate writes it"
                if args.folder.exists() else "no such folder")
        parser.exit(2, f"supercav.plot: error: {args.folder}: {what}\n")
    if (args.folder / "results.csv").is_file():
        parser.exit(2, f"supercav.plot: error: {args.folder}: is a sweep folder; this command draws a run folder "
                       "(a sweep's figures: supercav.plot.metric_panels(pandas.read_csv(results.csv), key))\n")
    if not csv.is_file():
        exported = [name for name in ("run.mat", "run.h5") if (args.folder / name).is_file()]
        why = (f"; the folder holds {exported[0]}: figures are drawn from a CSV run folder (supercav simulate "
               f"without --format) or, in Python, from the Result of supercav.simulate") if exported else ""
        parser.exit(2, f"supercav.plot: error: {csv}: no such file{why}\n")
    if args.dpi <= 0:
        parser.exit(2, f"supercav.plot: error: --dpi: must be > 0, got {args.dpi}\n")
    for path in save_run_figures(RunFolder.read(args.folder), args.folder, args.format, args.dpi):
        print(path)
    return 0


# The study figures (sweeps, Monte Carlo, boundary searches) live with the
# report generator; they are part of this module's public set.
from .study_plots import boundary_evaluations, metric_distributions, metric_panels, trajectory_overlay  # noqa: E402,F401

if __name__ == "__main__":
    sys.exit(main())
