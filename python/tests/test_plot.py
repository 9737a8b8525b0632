"""Run figures: what they draw (line data, shaded spans, limits, divergence), and the command line."""

import json
import subprocess
import sys

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest

import supercav
from supercav import plot

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def paper_run():
    return supercav.simulate(**{"simulation.duration": 1.5})


def lines_by_label(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def span_extent(patch):
    """(start, end) in data x of an axvspan rectangle."""
    xs = patch.get_xy()[:, 0] if hasattr(patch, "get_xy") else None
    return float(np.min(xs)), float(np.max(xs))


def test_backend_needs_no_display():
    assert matplotlib.get_backend().lower() == "agg"


def test_trajectory_figure_draws_height_reference_error_and_immersion(paper_run):
    fig = plot.trajectory_figure(paper_run)
    height, error, immersion = fig.axes
    lines = lines_by_label(height)
    np.testing.assert_array_equal(lines["height $-z$"].get_ydata(), -paper_run.trajectory["z"])
    np.testing.assert_array_equal(lines["reference $-z_{ref}$"].get_ydata(), -paper_run.trajectory["z_ref"])
    np.testing.assert_array_equal(error.get_lines()[0].get_ydata(),
                                  1e3 * (paper_run.trajectory["z"] - paper_run.trajectory["z_ref"]))
    np.testing.assert_array_equal(immersion.get_lines()[0].get_ydata(), 1e3 * paper_run.trajectory["immersion"])
    assert "[mm]" in error.get_ylabel() and "[mm]" in immersion.get_ylabel()
    assert immersion.get_xlabel() == "time $t$ [s]"
    assert fig._suptitle.get_text() == "Trajectory and planing: paper\nsimulation.duration = 1.5"


def test_planing_shading_covers_one_row_episodes():
    # Rows of a hand-made trajectory: an episode of one row keeps the width of its row (the last row has none after it).
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    mode = np.array([0, 1, 0, 0, 2, 2, 0, 1])
    run = {c: np.zeros_like(t) for c in ("z", "z_ref", "immersion")} | {"t": t, "mode": mode}
    assert plot.planing_spans(run) == [(0.1, 0.2, 1), (0.4, 0.6, 2), (0.7, 0.7, 1)]
    fig = plot.trajectory_figure(run)
    spans = sorted(span_extent(p) for p in fig.axes[0].patches)
    np.testing.assert_allclose(spans, [(0.1, 0.2), (0.4, 0.6), (0.7, 0.7)])


def test_planing_shading_shows_every_recorded_episode(paper_run):
    # decimate = 10 leaves one row per 1 ms; the episodes come from every 0.1 ms step.
    assert paper_run.scenario["output"]["decimate"] == 10
    episodes = paper_run.planing_episodes
    assert len(episodes) == paper_run.metrics["planing_episodes"] > 0
    assert np.all(episodes["start"] <= episodes["end"]) and np.all(episodes["end"][:-1] <= episodes["start"][1:])
    assert set(episodes["mode"]) <= {1, 2}
    # Row by row, the decimated trajectory misses some of them.
    assert len(plot.planing_spans(paper_run.trajectory)) < len(episodes)
    fig = plot.trajectory_figure(paper_run)
    for ax in fig.axes:
        spans = sorted(span_extent(p) for p in ax.patches)
        assert spans == sorted(zip(episodes["start"].tolist(), episodes["end"].tolist()))


def test_the_cli_writes_the_episodes_python_records(cli, tmp_path):
    folder = tmp_path / "run"
    subprocess.run([cli, "simulate", "--set", "simulation.duration=1.5", "--out", str(folder)], check=True,
                   capture_output=True)
    written = plot.RunFolder.read(folder).planing_episodes
    recorded = supercav.simulate(**{"simulation.duration": 1.5}).planing_episodes
    assert (folder / "planing_episodes.csv").read_text().splitlines()[0] == "start,end,mode"
    np.testing.assert_array_equal(written, recorded)


def test_deflection_limits_are_drawn(paper_run):
    limited = supercav.simulate(**{"simulation.duration": 0.5, "actuator.max_deflection": 0.5})
    fig = plot.controls_figure(limited)
    for ax in fig.axes[:2]:
        levels = sorted(line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == "--")
        assert levels == [-0.5, 0.5]
    unlimited = plot.controls_figure(paper_run)
    assert not [line for line in unlimited.axes[0].get_lines() if line.get_linestyle() == "--"]


def test_a_diverged_run_is_marked_and_scaled_to_its_valid_part():
    run = supercav.simulate(**{"actuator.bandwidth": 60})
    assert run.metrics["diverged"]
    until = plot.valid_until(run)
    assert 0 < until < run.metrics["diverged_at"]
    fig = plot.controls_figure(run)
    fin = fig.axes[0]
    markers = [line for line in fin.get_lines() if line.get_label().startswith("diverged at")]
    assert len(markers) == 1 and markers[0].get_xdata()[0] == run.metrics["diverged_at"]
    t = run.trajectory["t"]
    valid = run.trajectory["delta_f"][t <= until]
    low, high = fin.get_ylim()
    assert low <= valid.min() and valid.max() <= high
    assert np.abs(run.trajectory["delta_f_cmd"]).max() > 10 * max(abs(low), abs(high))


def test_a_diverged_runs_axes_show_the_vehicle_leaving_its_track():
    # With a slow actuator the command runs past a quarter turn while the vehicle
    # is still on track: the axes must go on to where the fin itself does.
    run = supercav.simulate(**{"actuator.bandwidth": 30})
    assert run.metrics["diverged"]
    t, tr = run.trajectory["t"], run.trajectory
    command_lost = t[np.abs(tr["delta_f_cmd"]) > np.pi / 2][0]
    until = plot.valid_until(run)
    assert until > command_lost
    # The last physical sample: every deflection within a quarter turn up to it, not one after it.
    assert np.all(np.abs(tr["delta_f"][t <= until]) <= np.pi / 2) and np.all(np.abs(tr["delta_c"][t <= until]) <= np.pi / 2)
    assert np.abs(tr["delta_f"][t > until][0]) > np.pi / 2 or np.abs(tr["delta_c"][t > until][0]) > np.pi / 2
    error_mm = 1e3 * np.abs(tr["z"] - tr["z_ref"])[t <= until]
    _, error, immersion = plot.trajectory_figure(run).axes
    assert max(np.abs(error.get_ylim())) >= error_mm.max()
    assert np.ptp(immersion.get_ylim()) > 1.0  # mm: not a flat panel's hairline range


def test_a_run_that_leaves_the_validity_envelope_is_marked():
    with pytest.warns(supercav.RunWarning):
        run = supercav.simulate(**{"actuator.bandwidth": 141})
    assert run.metrics["valid"] is False and not run.metrics["diverged"]
    for fig in (plot.trajectory_figure(run), plot.controls_figure(run)):
        markers = [line for line in fig.axes[0].get_lines()
                   if line.get_label().startswith("leaves the validity envelope at")]
        assert len(markers) == 1 and markers[0].get_xdata()[0] == run.metrics["invalid_at"]
    valid = plot.trajectory_figure(supercav.simulate(**{"simulation.duration": 0.3}))
    assert not [line for line in valid.axes[0].get_lines() if line.get_linestyle() == "-."]


def test_figures_of_a_folder_written_by_the_cli(cli, tmp_path):
    folder = tmp_path / "run"
    subprocess.run([cli, "simulate", "--set", "simulation.duration=0.5", "--set", "maneuver.amplitude=10",
                    "--out", str(folder)], check=True, capture_output=True)
    run = plot.RunFolder.read(folder)
    assert run.name == "paper" and run.metrics == json.loads((folder / "metrics.json").read_text())
    assert plot.figure_title(run, "x") == "x: paper\nmaneuver.amplitude = 10, simulation.duration = 0.5"
    assert plot.main([str(folder), "--format", "svg", "--dpi", "90"]) == 0
    assert (folder / "trajectory.svg").read_text().lstrip().startswith("<?xml")
    assert plot.main([str(folder)]) == 0
    assert (folder / "controls.png").read_bytes()[:8] == PNG_SIGNATURE
    assert plot.main([str(folder), "--format", "pdf"]) == 0
    assert (folder / "controls.pdf").read_bytes()[:4] == b"%PDF"
    # The figures are the folder's own: a new run replaces it with them (make run, twice).
    again = subprocess.run([cli, "simulate", "--set", "simulation.duration=0.2", "--out", str(folder), "--force"],
                           capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert not list(folder.glob("trajectory.*g")) and not list(folder.glob("*.pdf"))
    assert json.loads((folder / "metrics.json").read_text())["simulated_time"] == pytest.approx(0.2)


def test_a_title_with_many_changed_keys_is_wrapped_between_keys(source_dir):
    run = supercav.simulate(str(source_dir / "scenarios" / "constrained.toml"), **{"simulation.duration": 0.05})
    title = plot.figure_title(run, "x")
    lines = title.split("\n")[1:]
    assert len(lines) > 1 and all(len(line) <= plot._TITLE_WIDTH for line in lines)
    items = ", ".join(lines).split(", ")
    assert "controller.type = receding_horizon" in items and all(" = " in item for item in items)
    fig = plot.controls_figure(run)
    fig.canvas.draw()
    box = fig._suptitle.get_window_extent()
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width  # inside the figure


def test_a_folders_run_is_named_by_its_scenario_file(cli, tmp_path):
    scenario = tmp_path / "bob.toml"
    scenario.write_text('name = "Bob\'s run"\n[simulation]\nduration = 0.05\n')
    folder = tmp_path / "folder"
    subprocess.run([cli, "simulate", str(scenario), "--out", str(folder)], check=True, capture_output=True)
    run = plot.RunFolder.read(folder)
    assert run.name == "Bob's run"
    assert "name" not in run.scenario and plot.figure_title(run, "x").startswith("x: Bob's run\n")


def test_plot_module_help_and_bad_arguments(tmp_path, python_env):
    run = [sys.executable, "-m", "supercav.plot"]
    shown = subprocess.run([*run, "--help"], capture_output=True, text=True, env=python_env)
    assert shown.returncode == 0 and "--format {png,pdf,svg}" in shown.stdout and "--dpi" in shown.stdout
    missing = subprocess.run([*run, str(tmp_path)], capture_output=True, text=True, env=python_env)
    assert missing.returncode == 2
    assert missing.stderr == f"supercav.plot: error: {tmp_path}/trajectory.csv: no such file\n"
    (tmp_path / "trajectory.csv").write_text("t\n")
    given_the_file = subprocess.run([*run, str(tmp_path / "trajectory.csv")], capture_output=True, text=True,
                                    env=python_env)
    assert given_the_file.returncode == 2
    assert given_the_file.stderr == (f"supercav.plot: error: {tmp_path}/trajectory.csv: is a file; this command "
                                     "takes a run folder, as supercav simulate writes it\n")
    (tmp_path / "trajectory.csv").unlink()
    nowhere = subprocess.run([*run, str(tmp_path / "none")], capture_output=True, text=True, env=python_env)
    assert nowhere.returncode == 2 and nowhere.stderr == f"supercav.plot: error: {tmp_path}/none: no such folder\n"
    sweep_folder = tmp_path / "sweep"
    sweep_folder.mkdir()
    (sweep_folder / "results.csv").write_text("run\n")
    swept = subprocess.run([*run, str(sweep_folder)], capture_output=True, text=True, env=python_env)
    assert swept.returncode == 2 and swept.stderr.startswith(f"supercav.plot: error: {sweep_folder}: is a sweep folder")
    (tmp_path / "run.h5").write_bytes(b"")  # a folder written with --format hdf5
    exported = subprocess.run([*run, str(tmp_path)], capture_output=True, text=True, env=python_env)
    assert exported.returncode == 2
    assert exported.stderr.startswith(f"supercav.plot: error: {tmp_path}/trajectory.csv: no such file; "
                                      "the folder holds run.h5: figures are drawn from a CSV run folder")


def test_save_figure_takes_a_str_or_a_path_and_refuses_an_unknown_suffix(paper_run, tmp_path):
    as_str = plot.save_figure(plot.trajectory_figure(paper_run), str(tmp_path / "a.png"))
    as_path = plot.save_figure(plot.trajectory_figure(paper_run), tmp_path / "b.png")
    assert as_str == tmp_path / "a.png" and as_str.read_bytes()[:8] == PNG_SIGNATURE
    assert as_path.read_bytes() == as_str.read_bytes()  # no metadata: the same figure, the same bytes
    upper = plot.save_figure(plot.trajectory_figure(paper_run), tmp_path / "c.PNG")
    assert upper.read_bytes() == as_str.read_bytes()  # matplotlib reads the suffix in either case
    fig = plot.trajectory_figure(paper_run)
    with pytest.raises(supercav.InputError) as error:
        plot.save_figure(fig, tmp_path / "a.jpg")
    assert str(error.value) == (f"save_figure: {tmp_path}/a.jpg: the name must end in .png, .pdf or .svg "
                                "(the format is read from it)")
    assert not (tmp_path / "a.jpg").exists()
    assert plt.fignum_exists(fig.number)  # refused before anything was done: it can be saved under another name
    plt.close(fig)
