"""Figures of parameter studies made by ``supercav sweep`` and ``supercav boundary``.

Each function takes data (a results.csv as a pandas DataFrame, trajectory.csv
frames, a boundary JSON object) and returns a matplotlib Figure; saving it is
the caller's business. Statistics over the runs at one parameter value are the
median (line) and the min-max range (band) over the runs that did not diverge,
because a few noisy runs should not move the line and a diverged run's metrics
cover only the time before it diverged; the diverged share is its own panel.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from . import _supercav
from .quantities import all_quantities, axis_label

_METRICS = tuple(q.name for q in all_quantities() if q.kind == "metric")
# The metrics the figures can draw, numbers of the runs that did not diverge: not
# the stop and invalidity reasons (text), nor diverged_at, which none of those runs has.
_DRAWN_METRICS = tuple(name for name in _METRICS if name not in ("stop_reason", "invalid_reason", "diverged_at"))
#: Metrics shown by default: every one the figures draw but the invalidity
#: time, which exists only for some runs.
DEFAULT_METRICS: tuple[str, ...] = tuple(name for name in _DRAWN_METRICS if name != "invalid_at")

# Ratio of largest to smallest positive value above which an axis is logarithmic.
_LOG_SPAN = 20.0


def metric_label(name: str) -> str:
    """Axis label of a metric or scenario key with symbol and unit, from the
    engine's table; the diverged flag reads as a share. Unknown names are
    returned as they are."""
    if name == "diverged":
        return "share of runs diverged"
    return axis_label(name)


def _metric_names(metrics: str | Sequence[str], results: pd.DataFrame, function: str) -> list[str]:
    """`metrics` as a list (one name alone is a list of one), each a metric
    column of `results` the figures draw; raises InputError for an empty list,
    and naming another name with the metrics there are to draw."""
    names = [metrics] if isinstance(metrics, str) else list(metrics)
    if not names:
        raise _supercav.InputError(f"{function}: metrics: none given")
    known = [column for column in results.columns if column in _DRAWN_METRICS]
    for name in names:
        if name not in known:
            raise _supercav.InputError(f"{function}: metrics: {name!r} is not a metric the figures draw; those of the "
                                       f"results: {', '.join(known) or 'none'}")
    return names


def _check_swept(name: str, argument: str, results: pd.DataFrame, function: str) -> None:
    """Raises InputError when `name` is not a swept or sampled column of
    `results` (a metric, the run or the seed is not), listing those that are."""
    swept = [column for column in results.columns if column not in _METRICS and column not in ("run", "seed")]
    if name not in swept:
        raise _supercav.InputError(f"{function}: {argument}: {name!r} is not a swept or sampled key of the results; "
                                   f"their swept and sampled keys: {', '.join(swept) or 'none'}")


def _wants_log(values: np.ndarray) -> bool:
    finite = values[np.isfinite(values)]
    return finite.size > 0 and finite.min() > 0 and finite.max() / finite.min() >= _LOG_SPAN


def _panel_grid(count: int, columns: int, width: float, height: float, sharex: bool = False):
    rows = math.ceil(count / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(width * columns, height * rows), sharex=sharex, squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:count])


def metric_panels(
    results: pd.DataFrame,
    key: str,
    metrics: str | Sequence[str] = DEFAULT_METRICS,
    hue: str | None = None,
    title: str | None = None,
    columns: int = 4,
) -> Figure:
    """One panel per metric against the swept parameter ``key``: median over the
    runs at each value that did not diverge, with their min-max band (a value
    where every run diverged has no point); the ``diverged`` panel shows the
    diverged share of all runs. With ``hue`` (another swept column), one line per
    value of it. ``metrics`` names the panels (one name alone gives one panel).
    Axes turn logarithmic when the values span more than a factor of 20.
    Raises InputError for a key or hue that is not a swept or sampled column
    of ``results``, a metric it has that the figures do not draw, or no
    metrics."""
    _check_swept(key, "key", results, "metric_panels")
    if hue is not None:
        _check_swept(hue, "hue", results, "metric_panels")
    metrics = _metric_names(metrics, results, "metric_panels")
    groups = [(None, results)] if hue is None else list(results.groupby(hue, sort=True))
    fig, axes = _panel_grid(len(metrics), columns, 3.6, 2.7, sharex=True)
    log_x = _wants_log(results[key].to_numpy(dtype=float))
    for ax, metric in zip(axes, metrics):
        spans = []
        for index, (label, frame) in enumerate(groups):
            by_value = frame.groupby(key)[metric]
            values = np.array(list(by_value.groups), dtype=float)
            line_label = None if hue is None else f"{hue} = {label}"
            if metric == "diverged":
                share = by_value.mean().to_numpy(dtype=float)
                ax.plot(values, share, marker="o", markersize=3, color=f"C{index}", label=line_label)
                continue
            kept = frame[~frame["diverged"].astype(bool)].groupby(key)[metric]
            median = kept.median().reindex(values).to_numpy(dtype=float)
            low = kept.min().reindex(values).to_numpy(dtype=float)
            high = kept.max().reindex(values).to_numpy(dtype=float)
            ax.plot(values, median, marker="o", markersize=3, color=f"C{index}", label=line_label)
            ax.fill_between(values, low, high, color=f"C{index}", alpha=0.2, linewidth=0)
            spans.append(np.concatenate([low, high]))
        if log_x:
            ax.set_xscale("log")
        if spans and _wants_log(np.concatenate(spans)):
            ax.set_yscale("log")
        ax.set_ylabel(metric_label(metric), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for ax in axes[-columns:]:
        ax.set_xlabel(metric_label(key), fontsize=8)
        ax.tick_params(labelbottom=True)
    if hue is not None:
        axes[0].legend(fontsize=7)
    fig.suptitle(title or f"metrics against {key} (median and min-max over runs that did not diverge)")
    fig.tight_layout()
    return fig


def trajectory_overlay(
    trajectories: Mapping[str, pd.DataFrame],
    title: str | None = None,
    window: tuple[float, float] | None = None,
) -> Figure:
    """Trajectories of several runs on shared time axes (as the paper's Fig. 9):
    height -z with its reference, immersion of the transom, fin and cavitator
    deflections. ``trajectories`` maps a label to a trajectory.csv frame, drawn
    in that order (put the noisiest first so it does not hide the others);
    ``window`` limits the time axis, s. Raises TypeError when ``trajectories``
    is not a mapping (a list has no labels for the legend)."""
    if not isinstance(trajectories, Mapping):
        raise TypeError(f"trajectory_overlay: trajectories must map a label to a trajectory frame, as "
                        f"{{'15 m': run.to_dataframe()}}, not {type(trajectories).__name__}")
    panels = [
        ("height $-z$ [m]", lambda t: -t["z"]),
        (axis_label("immersion", unit="mm"), lambda t: 1e3 * t["immersion"]),
        (axis_label("delta_f"), lambda t: t["delta_f"]),
        (axis_label("delta_c"), lambda t: t["delta_c"]),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for index, (label, trajectory) in enumerate(trajectories.items()):
        if window is not None:
            trajectory = trajectory[trajectory["t"].between(*window)]
        color = f"C{index}"  # explicit, so the reference lines do not shift the colour cycle
        for ax, (_, column) in zip(axes, panels):
            ax.plot(trajectory["t"], column(trajectory), linewidth=0.8, color=color, label=label)
        axes[0].plot(trajectory["t"], -trajectory["z_ref"], linestyle="--", linewidth=0.8, color=color)
    for ax, (name, _) in zip(axes, panels):
        ax.set_ylabel(name, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, title="dashed: reference", title_fontsize=7)
    axes[-1].set_xlabel(axis_label("t"))
    fig.suptitle(title or "trajectories")
    fig.tight_layout()
    return fig


def metric_distributions(
    results: pd.DataFrame, metrics: str | Sequence[str] = DEFAULT_METRICS, title: str | None = None, columns: int = 4
) -> Figure:
    """Histogram of every metric over the runs (a Monte Carlo study), with the
    median marked. Metrics that are the same in every run are named in the
    title instead of drawn; when no metric varies, the figure is that title
    alone. Raises InputError for a metric it has that the figures do not
    draw, or for no metrics."""
    metrics = _metric_names(metrics, results, "metric_distributions")
    varying = [m for m in metrics if m != "diverged" and results[m].nunique(dropna=True) > 1]
    constant = [m for m in metrics if m != "diverged" and results[m].nunique(dropna=True) == 1]
    diverged = int(results["diverged"].sum()) if "diverged" in results else 0
    heading = title or f"distributions over the {len(results) - diverged} of {len(results)} runs that did not diverge (dashed: median)"
    same = ", ".join(f"{metric_label(m)} = {results[m].dropna().iloc[0]:g}" for m in constant)
    # Wrapped to the figure's width, about 32 characters a panel column.
    lines = [heading] + (textwrap.wrap(f"the same in every run: {same}", width=32 * columns) if same else [])
    if varying:
        fig, axes = _panel_grid(len(varying), columns, 3.4, 2.5)
    else:
        # A grid of no panels has no rows, which matplotlib refuses.
        fig, axes = plt.figure(figsize=(3.4 * columns, 0.3 + 0.25 * len(lines))), []
    for ax, metric in zip(axes, varying):
        values = results.loc[~results["diverged"].astype(bool), metric].to_numpy(dtype=float)
        values = values[np.isfinite(values)]
        ax.hist(values, bins=40)
        if values.size:
            ax.axvline(np.median(values), color="black", linewidth=0.8, linestyle="--")
        ax.set_xlabel(metric_label(metric), fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle("\n".join(lines))
    fig.tight_layout()
    return fig


def boundary_evaluations(boundary: Mapping, title: str | None = None) -> Figure:
    """The evaluations of a boundary search (``supercav boundary --json``): share
    of tracking runs and median max |z - z_ref| at every evaluated value, with
    the tracking limit and the final bracket. A value "tracks" when its share
    of tracking runs reaches the search's required fraction."""
    evaluations = boundary["evaluations"]
    values = np.array([e["value"] for e in evaluations])
    fractions = np.array([e["tracking_fraction"] for e in evaluations])
    errors = np.array([np.median([m["max_abs_z_error"] for m in e["metrics"]]) for e in evaluations])
    tracking = np.array([e["stable"] for e in evaluations])
    limit = boundary["criterion"]["max_z_error"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for ax, ys in ((top, fractions), (bottom, errors)):
        ax.scatter(values[tracking], ys[tracking], color="tab:green", label="tracks", zorder=3)
        ax.scatter(values[~tracking], ys[~tracking], color="tab:red", marker="x", label="does not track", zorder=3)
        ax.axvspan(min(boundary["bracket"]), max(boundary["bracket"]), color="grey", alpha=0.3)
        ax.grid(True, alpha=0.3)
    top.axhline(boundary["criterion"]["stable_fraction"], color="black", linewidth=0.8, linestyle="--")
    top.set_ylabel("share of runs tracking")
    top.legend(fontsize=8)
    bottom.axhline(limit, color="black", linewidth=0.8, linestyle="--")
    bottom.set_yscale("log")
    bottom.set_ylabel("median " + axis_label("max_abs_z_error"))
    bottom.set_xlabel(metric_label(boundary["key"]))
    fig.suptitle(title or f"tracking boundary of {boundary['key']}: {boundary['boundary']:.4g} "
                          f"(tracks: no divergence, max |z - z_ref| < {limit:g} m)")
    fig.tight_layout()
    return fig
