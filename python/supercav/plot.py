"""Figures of single runs, in the manner of the paper's Figs. 5 and 6.

Every function takes a run: a ``supercav.Result`` or any mapping from the
trajectory.csv column names to arrays (a dict or a pandas DataFrame), and
returns a matplotlib Figure. ``python3 -m supercav.plot FOLDER`` draws the run
written by ``supercav simulate`` into that folder.

The figures of studies are here too: ``metric_panels`` (metrics against a
swept key), ``trajectory_overlay`` (several runs, as the paper's Fig. 9),
``metric_distributions`` (a Monte Carlo) and ``boundary_evaluations`` (a
``supercav boundary --json`` search).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

PLANING_COLOURS = {1: ("tab:red", "bottom planing"), 2: ("tab:purple", "top planing")}


def read_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a trajectory.csv file as float arrays, keyed by header name."""
    table = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.asarray(table[name], dtype=float) for name in table.dtype.names}


def _columns(run):
    """The trajectory mapping of a Result, or the mapping itself."""
    return getattr(run, "trajectory", run)


def _shade_planing(ax, t: np.ndarray, mode: np.ndarray) -> None:
    """Marks the time spans spent in each planing mode."""
    for value, (colour, label) in PLANING_COLOURS.items():
        inside = np.concatenate(([False], mode == value, [False]))
        edges = np.flatnonzero(np.diff(inside.astype(int)))
        for n, (start, stop) in enumerate(zip(edges[::2], edges[1::2])):
            ax.axvspan(t[start], t[stop - 1], color=colour, alpha=0.15, lw=0, label=label if n == 0 else None)


def trajectory_figure(run) -> plt.Figure:
    """Depth against its reference with planing marked, and the immersion depth."""
    trajectory = _columns(run)
    t = np.asarray(trajectory["t"])
    mode = np.asarray(trajectory["mode"])
    fig, (depth, immersion) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), height_ratios=(2, 1))
    depth.plot(t, -np.asarray(trajectory["z_ref"]), "k--", lw=1, label="reference")
    depth.plot(t, -np.asarray(trajectory["z"]), "tab:blue", lw=1.5, label="nose height −z")
    _shade_planing(depth, t, mode)
    depth.set_ylabel("height −z [m]")
    depth.legend(loc="upper right", fontsize="small")
    depth.grid(alpha=0.3)
    immersion.plot(t, 1000 * np.asarray(trajectory["immersion"]), "tab:red", lw=1)
    _shade_planing(immersion, t, mode)
    immersion.set_ylabel("immersion h [mm]")
    immersion.set_xlabel("time [s]")
    immersion.grid(alpha=0.3)
    fig.suptitle("Trajectory and planing")
    fig.tight_layout()
    return fig


def controls_figure(run) -> plt.Figure:
    """Fin and cavitator deflections (actual and commanded) and the pitch rate."""
    trajectory = _columns(run)
    t = np.asarray(trajectory["t"])
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    for ax, name, label in zip(axes[:2], ("delta_f", "delta_c"), ("fin δf", "cavitator δc")):
        ax.plot(t, np.asarray(trajectory[f"{name}_cmd"]), color="0.6", lw=0.8, label="commanded")
        ax.plot(t, np.asarray(trajectory[name]), "tab:blue", lw=1.2, label="actual")
        ax.set_ylabel(f"{label} [rad]")
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(alpha=0.3)
    axes[2].plot(t, np.asarray(trajectory["q"]), "tab:green", lw=1.2)
    axes[2].set_ylabel("pitch rate q [rad/s]")
    axes[2].set_xlabel("time [s]")
    axes[2].grid(alpha=0.3)
    for ax in axes:
        _shade_planing(ax, t, np.asarray(trajectory["mode"]))
    fig.suptitle("Control deflections and pitch rate")
    fig.tight_layout()
    return fig


def save_run_figures(run, folder: str | Path) -> list[Path]:
    """Writes trajectory.png and controls.png into `folder`; returns their paths."""
    folder = Path(folder)
    paths = []
    for name, make in (("trajectory.png", trajectory_figure), ("controls.png", controls_figure)):
        fig = make(run)
        paths.append(folder / name)
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    return paths


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python3 -m supercav.plot RUN_FOLDER", file=sys.stderr)
        return 2
    folder = Path(argv[0])
    csv = folder / "trajectory.csv"
    if not csv.is_file():
        print(f"supercav.plot: error: {csv}: no such file", file=sys.stderr)
        return 2
    for path in save_run_figures(read_trajectory(csv), folder):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))


# The study figures (sweeps, Monte Carlo, boundary searches) live with the
# report generator; they are part of this module's public set.
from .study_plots import boundary_evaluations, metric_distributions, metric_panels, trajectory_overlay  # noqa: E402,F401
