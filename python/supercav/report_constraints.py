"""The report's section on control under actuator limits (studies/constraints.toml).

Both controllers fly the limited-actuator scenario (scenarios/constrained.toml:
6 s, divergence at 20 m of depth error) over a grid of deflection limits and two
rate limits, with several wall-noise seeds per point. The section shows, against the
deflection limit and per controller and rate limit, the share of runs that do not
diverge, the tracking error, the immersion and the share of controller samples
the actuators had to clip; and both controllers' trajectories under one pair of
limits. Seeds per point, limits and seed are read from the study's results and
the runs' scenario files, so the text follows the study files.

``constraint_figures(root)`` and ``constraint_section(root, figure)`` take the
folder ``make report`` writes (studies/constraints/results.csv,
trajectories/constrained_*/trajectory.csv).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from supercav import study_plots

STUDY = "constraints"
LIMIT, RATE, CONTROLLER = "actuator.max_deflection", "actuator.max_rate", "controller.type"
#: Display names of the controllers, in drawing order.
CONTROLLERS = {"feedback_linearizing": "paper's controller", "receding_horizon": "receding horizon"}
#: trajectories/<folder> of the runs drawn over time, by controller.
TRAJECTORIES = {"feedback_linearizing": "constrained_feedback_linearizing", "receding_horizon": "constrained_receding_horizon"}
#: The body radius R, m: immersion beyond it puts the whole tail section into the wall.
BODY_RADIUS = 0.0508

PANELS: list[tuple[str, str, Callable[[pd.Series], float]]] = [
    ("share of runs not diverged", "diverged", lambda s: 1.0 - s.mean()),
    ("median max |z - z_ref| [m]", "max_abs_z_error", lambda s: s.median()),
    ("median max immersion [m]", "max_immersion", lambda s: s.median()),
    ("median clamped fraction", "clamped_fraction", lambda s: s.median()),
]


def load_study(root: Path) -> pd.DataFrame:
    return pd.read_csv(root / "studies" / STUDY / "results.csv")


def seeds_per_point(results: pd.DataFrame) -> str:
    """'20 seeds per point' from the runs of each controller, rate and deflection limit."""
    counts = results.groupby([CONTROLLER, RATE, LIMIT]).size()
    low, high = int(counts.min()), int(counts.max())
    return f"{low} seeds per point" if low == high else f"{low}-{high} seeds per point"


def trajectory_scenario(root: Path) -> dict:
    """The scenario of the runs drawn over time, from their scenario files; the
    two controllers' runs must agree on the limits, the seed and the time grid."""
    scenarios = []
    for folder in TRAJECTORIES.values():
        with open(root / "trajectories" / folder / "scenario.toml", "rb") as file:
            scenarios.append(tomllib.load(file))
    shared = {(s["actuator"]["max_deflection"], s["actuator"]["max_rate"], s["cavity"]["noise"]["seed"],
               s["simulation"]["duration"], s["simulation"]["max_depth_error"]) for s in scenarios}
    if len(shared) != 1:
        raise ValueError(f"the trajectory runs differ in limits, seed or duration: {sorted(shared)}")
    return scenarios[0]


def limits_text(scenario: dict) -> str:
    """'+-15 deg (0.2618 rad) and 10 rad/s, noise seed 1'."""
    limit, rate = scenario["actuator"]["max_deflection"], scenario["actuator"]["max_rate"]
    seed = scenario["cavity"]["noise"]["seed"]
    return f"+-{math.degrees(limit):.0f} deg ({limit:g} rad) and {rate:g} rad/s, noise seed {seed}"


def limit_panels(results: pd.DataFrame) -> Figure:
    """One panel per quantity against the deflection limit; a line per controller
    (colour) and rate limit (solid: the lower rate, dashed: the higher)."""
    fig, axes = plt.subplots(1, len(PANELS), figsize=(3.6 * len(PANELS), 3.0), squeeze=False)
    rates = sorted(results[RATE].unique())
    for ax, (label, metric, statistic) in zip(axes.flat, PANELS):
        for index, controller in enumerate(CONTROLLERS):
            for style, rate in zip(("-", "--", ":"), rates):
                runs = results[(results[CONTROLLER] == controller) & (results[RATE] == rate)]
                if runs.empty:
                    continue
                by_limit = runs.groupby(LIMIT)[metric].agg(statistic)
                ax.plot(by_limit.index, by_limit.to_numpy(dtype=float), style, marker="o", markersize=3,
                        color=f"C{index}", label=f"{CONTROLLERS[controller]}, {rate:g} rad/s")
        if metric == "max_immersion":
            ax.axhline(BODY_RADIUS, color="grey", linewidth=0.8, linestyle=":")
        if metric == "max_abs_z_error" and (results[metric] > 0).all():
            ax.set_yscale("log")
        ax.set_xlabel("deflection limit [rad]")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"both controllers under deflection and rate limits ({seeds_per_point(results)}; dotted: body radius R)")
    fig.tight_layout()
    return fig


def constraint_figures(root: Path) -> dict[str, Figure]:
    """The section's figures by file stem."""
    trajectories = {
        CONTROLLERS[c]: pd.read_csv(root / "trajectories" / folder / "trajectory.csv")
        for c, folder in TRAJECTORIES.items()
    }
    return {
        "constraints": limit_panels(load_study(root)),
        "constrained_trajectories": study_plots.trajectory_overlay(
            trajectories, title=f"{limits_text(trajectory_scenario(root))}, both channels (scenarios/constrained.toml)"
        ),
    }


def _millimetres(metres: float) -> str:
    return f"{metres * 1e3:.1f} mm" if np.isfinite(metres) else "-"


def summary_table(results: pd.DataFrame) -> str:
    """Per controller, rate and deflection limit: runs kept, error, immersion, clamping."""
    rows = [
        "| controller | rate limit | deflection limit | not diverged | median max \\|z - z_ref\\| | "
        "max immersion (worst run) | median clamped fraction |",
        "|---|---|---|---|---|---|---|",
    ]
    for (controller, rate, limit), runs in results.groupby([CONTROLLER, RATE, LIMIT], sort=True):
        kept = runs[~runs["diverged"].astype(bool)]
        rows.append(
            f"| {CONTROLLERS.get(controller, controller)} | {rate:g} rad/s | {limit:g} rad | "
            f"{len(kept)}/{len(runs)} | {_millimetres(kept['max_abs_z_error'].median())} | "
            f"{_millimetres(runs['max_immersion'].max())} | {runs['clamped_fraction'].median():.3g} |"
        )
    return "\n".join(rows)


def lag_behind_reference(trajectory: pd.DataFrame) -> float:
    """s by which the height trails the reference in the climb: the delay between
    the reference and the vehicle passing half the peak height on the way up."""
    height, reference = -trajectory["z"].to_numpy(), -trajectory["z_ref"].to_numpy()
    half = 0.5 * reference.max()
    t = trajectory["t"].to_numpy()
    return float(t[np.argmax(height >= half)] - t[np.argmax(reference >= half)])


def trajectory_text(root: Path) -> str:
    lines = []
    for controller, folder in TRAJECTORIES.items():
        trajectory = pd.read_csv(root / "trajectories" / folder / "trajectory.csv")
        metrics = pd.read_json(root / "trajectories" / folder / "metrics.json", typ="series")
        stop = metrics.get("stop_reason") or "ran to the end"
        diverged = f"diverged at {metrics['diverged_at']:.2f} s ({stop})" if metrics["diverged"] else "did not diverge"
        lines.append(
            f"- **{CONTROLLERS[controller]}**: {diverged}; peak height {-trajectory['z'].min():.2f} m "
            f"(reference {-trajectory['z_ref'].min():.2f} m), max |z - z_ref| "
            f"{_millimetres(metrics['max_abs_z_error'])}, lag at half height "
            f"{lag_behind_reference(trajectory) * 1e3:.0f} ms, max immersion {_millimetres(metrics['max_immersion'])}, "
            f"clamped fraction {metrics['clamped_fraction']:.3g}."
        )
    return "\n".join(lines)


def constraint_section(root: Path, figure: Callable[[str, str], str], number: int) -> str:
    """The Markdown section; ``figure(stem, caption)`` renders a figure link."""
    results = load_study(root)
    scenario = trajectory_scenario(root)
    case = limits_text(scenario)
    simulation = scenario["simulation"]
    return f"""## {number}. Control under actuator limits

The paper's open problem: the paper's controller does not know the actuators'
limits, so a command they cannot follow is clipped and the inversion it relies
on breaks. The receding-horizon controller (`controller.type =
"receding_horizon"`, docs/control.md) plans within the limits. Both fly
`scenarios/constrained.toml` ({simulation["duration"]:g} s, divergence only beyond {simulation["max_depth_error"]:g} m of depth error)
with the limits of `studies/constraints.toml` on both channels; {seeds_per_point(results)}
(wall-noise seeds). The *clamped fraction* is the share of controller samples whose
command the actuators had to clip.

{figure("constraints", "Against the deflection limit, per controller (colour) and rate limit (line style): share of runs that do not diverge, tracking error, immersion and clamped fraction.")}

{summary_table(results)}

At {case}:

{trajectory_text(root)}

{figure("constrained_trajectories", f"Both controllers at {case}: height and reference, immersion, deflections.")}
"""
