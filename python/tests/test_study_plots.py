"""Study figures render to PNG from sweep frames, Results and boundary JSON."""

import json
import subprocess

import numpy as np
import pytest

import supercav
from supercav import plot

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SWEEP = {
    "set": {"simulation.duration": 1.0},
    "grid": {"maneuver.amplitude": [10.0, 20.0]},
    "monte_carlo": {"runs": 3, "seed": 2, "cavity.noise.seed": "per-run"},
}


def render(fig, path):
    fig.savefig(path)
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 10_000
    return fig


def test_metric_panels_and_distributions(tmp_path):
    rows = supercav.sweep(SWEEP)
    fig = render(plot.metric_panels(rows, "maneuver.amplitude"), tmp_path / "panels.png")
    assert [ax for ax in fig.axes if ax.get_visible()][-1].get_xlabel() == "manoeuvre amplitude $A$ [m]"
    render(plot.metric_distributions(rows), tmp_path / "distributions.png")


def test_unknown_columns_are_named_with_the_known_ones():
    rows = supercav.sweep(SWEEP)
    with pytest.raises(supercav.InputError) as error:
        plot.metric_panels(rows, "maneuver.amplitude", metrics=["max_abs_z_error", "max_z_error"])
    assert str(error.value).startswith("metric_panels: metrics: 'max_z_error' is not a metric the figures draw; "
                                       "those of the results: diverged, ")
    known = str(error.value).split(": ")[-1].split(", ")
    assert "max_abs_z_error" in known and "stop_reason" not in known and "invalid_reason" not in known
    assert "diverged_at" not in known
    with pytest.raises(supercav.InputError, match=r"^metric_distributions: metrics: 'rms' is not a metric the figures draw"):
        plot.metric_distributions(rows, metrics=["rms"])
    # A text column, a swept key, or the divergence time (which the drawn runs, those that did not
    # diverge, lack) is a column of the results, but no metric to draw.
    for column in ("stop_reason", "maneuver.amplitude", "diverged_at"):
        with pytest.raises(supercav.InputError, match=rf"^metric_panels: metrics: '{column}' is not a metric the figures draw"):
            plot.metric_panels(rows, "maneuver.amplitude", metrics=[column])
    with pytest.raises(supercav.InputError) as error:
        plot.metric_panels(rows, "maneuver.amplitud")
    assert str(error.value) == ("metric_panels: key: 'maneuver.amplitud' is not a swept or sampled key of the "
                                "results; their swept and sampled keys: maneuver.amplitude, cavity.noise.seed")
    with pytest.raises(supercav.InputError, match=r"^metric_panels: hue: 'seed.x' is not a swept or sampled key"):
        plot.metric_panels(rows, "maneuver.amplitude", hue="seed.x")
    # Metric columns are no parameter to draw against.
    for column in ("stop_reason", "max_abs_z_error"):
        with pytest.raises(supercav.InputError, match=rf"^metric_panels: key: '{column}' is not a swept or sampled key"):
            plot.metric_panels(rows, column)
    with pytest.raises(TypeError, match=r"^trajectory_overlay: trajectories must map a label to a trajectory frame"):
        plot.trajectory_overlay([rows])


def test_one_metric_may_be_named_alone():
    rows = supercav.sweep(SWEEP)
    for fig in (plot.metric_panels(rows, "maneuver.amplitude", metrics="max_abs_z_error"),
                plot.metric_distributions(rows, metrics="max_abs_z_error")):
        shown = [ax for ax in fig.axes if ax.get_visible()]
        assert len(shown) == 1 and "max|z - z_{ref}|" in shown[0].get_ylabel() + shown[0].get_xlabel()
    # Every run lasts the full second: nothing to draw, the title names the value.
    fig = plot.metric_distributions(rows, metrics="simulated_time")
    assert not fig.axes and "the same in every run: simulated time $t_{end}$ [s] = 1" in fig._suptitle.get_text()
    # Many constant metrics wrap to the figure's width instead of running off both sides.
    fig = plot.metric_distributions(rows.assign(max_abs_z_error=0.0, max_immersion=0.0, planing_fraction=0.0),
                                    metrics=["simulated_time", "max_abs_z_error", "max_immersion", "planing_fraction"],
                                    columns=2)
    title_lines = fig._suptitle.get_text().split("\n")
    assert len(title_lines) > 2 and max(len(line) for line in title_lines[1:]) <= 64


def test_no_metrics_is_refused():
    rows = supercav.sweep(SWEEP)
    with pytest.raises(supercav.InputError, match=r"^metric_panels: metrics: none given$"):
        plot.metric_panels(rows, "maneuver.amplitude", metrics=[])
    with pytest.raises(supercav.InputError, match=r"^metric_distributions: metrics: none given$"):
        plot.metric_distributions(rows, metrics=[])


def test_medians_leave_out_diverged_runs_and_the_share_is_shown_apart():
    # Actuators drawn between 90 and 140 rad/s diverge on some runs: their
    # truncated metrics must not enter the median.
    rows = supercav.sweep({"set": {"simulation.duration": 1.2},
                           "grid": {"maneuver.amplitude": [15.0, 20.0]},
                           "monte_carlo": {"runs": 8, "seed": 3, "actuator.bandwidth": {"uniform": [90, 140]}}})
    fig = plot.metric_panels(rows, "maneuver.amplitude", metrics=("diverged", "max_abs_delta_f"))
    share, deflection = fig.axes[0].get_lines()[0], fig.axes[1].get_lines()[0]
    expected_share = rows.groupby("maneuver.amplitude")["diverged"].mean().to_numpy()
    np.testing.assert_array_equal(share.get_ydata(), expected_share)
    assert ((0 < expected_share) & (expected_share < 1)).all()
    tracked = rows[~rows["diverged"]]
    np.testing.assert_array_equal(deflection.get_ydata(),
                                  tracked.groupby("maneuver.amplitude")["max_abs_delta_f"].median().to_numpy())
    assert fig.axes[1].get_ylabel() == "max fin deflection $\\max|\\delta_f|$ [rad]"


def test_trajectory_overlay_draws_every_run(tmp_path):
    runs = {f"{a} m": supercav.simulate(**{"maneuver.amplitude": a, "simulation.duration": 1.0}).to_dataframe()
            for a in (15.0, 20.0)}
    fig = render(plot.trajectory_overlay(runs), tmp_path / "overlay.png")
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "15.0 m" in labels and "20.0 m" in labels


def test_boundary_evaluations_from_the_cli_json(cli, tmp_path):
    out = subprocess.run([cli, "boundary", "--key", "actuator.bandwidth", "--from", "40", "--to", "200",
                          "--tol", "20", "--set", "cavity.noise.amplitude=0", "--json"],
                         check=True, capture_output=True, text=True).stdout
    boundary = json.loads(out)
    fig = render(plot.boundary_evaluations(boundary), tmp_path / "boundary.png")
    labels = {handle.get_label() for handle in fig.axes[0].collections}
    assert labels == {"tracks", "does not track"}
    assert fig._suptitle.get_text().startswith("tracking boundary of actuator.bandwidth")
