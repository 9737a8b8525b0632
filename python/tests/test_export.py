"""Exports read back by other readers: scipy.io.loadmat and Octave for .mat, h5py for HDF5;
the engine's writers (supercav simulate --format) and Result.to_mat / to_hdf5 give the same tree."""

import shutil
import subprocess

import h5py
import numpy as np
import pytest
import scipy.io

import supercav
import supercav.plot

SETS = ["--set", "simulation.duration=0.3", "--set", "actuator.max_deflection=0.5"]
OVERRIDES = {"simulation.duration": 0.3, "actuator.max_deflection": 0.5}


@pytest.fixture(scope="module")
def run():
    return supercav.simulate(**OVERRIDES)


def cli_export(cli, folder, fmt):
    subprocess.run([cli, "simulate", *SETS, "--format", fmt, "--out", str(folder)], check=True, capture_output=True)
    return folder / ("run.mat" if fmt == "mat" else "run.h5")


def check_mat(mat, run):
    trajectory, metrics, scenario = mat["trajectory"], mat["metrics"], mat["scenario"]
    for name, column in run.trajectory.items():
        np.testing.assert_array_equal(trajectory[name], column, err_msg=name)
    assert str(mat["name"]) == "paper" and str(mat["scenario_toml"]) == run.scenario_toml
    assert str(mat["controller"]) == "feedback_linearizing"
    assert bool(metrics["diverged"]) is False and np.isnan(metrics["diverged_at"])
    assert bool(metrics["valid"]) is True and np.isnan(metrics["invalid_at"])  # no event, no time
    assert metrics["max_abs_z_error"] == run.metrics["max_abs_z_error"]
    assert int(metrics["planing_episodes"]) == run.metrics["planing_episodes"]
    for name in ("start", "end", "mode"):
        np.testing.assert_array_equal(mat["planing_episodes"][name], run.planing_episodes[name], err_msg=name)
    assert scenario["actuator"]["max_deflection"] == 0.5 and scenario["vehicle"]["V"] == 75.0
    assert bool(scenario["controller"]["planing_compensation"]) is True
    assert "Rc" not in scenario["cavity"]  # unset keys are absent
    assert str(mat["units"]["trajectory"]["q"]) == "rad/s"


def loadmat(path):
    return scipy.io.loadmat(path, simplify_cells=True)


def test_cli_mat_reads_back_with_scipy(cli, tmp_path, run):
    path = cli_export(cli, tmp_path / "mat", "mat")
    check_mat(loadmat(path), run)
    assert (tmp_path / "mat" / "scenario.toml").read_text() == run.scenario_toml
    assert not (tmp_path / "mat" / "trajectory.csv").exists()


def test_to_mat_writes_the_same_tree(tmp_path, run):
    check_mat(loadmat(run.to_mat(tmp_path / "python.mat")), run)


def test_a_run_without_planing_has_0x1_episode_columns_in_both_writers(cli, tmp_path, run):
    assert len(run.planing_episodes) == 0
    for path in (cli_export(cli, tmp_path / "mat", "mat"), run.to_mat(tmp_path / "python.mat")):
        episodes = scipy.io.loadmat(path)["planing_episodes"][0, 0]
        assert [episodes[name].shape for name in ("start", "end", "mode")] == [(0, 1)] * 3, path


def test_to_mat_writes_the_path_it_is_given_or_nothing(tmp_path, run):
    assert run.to_mat(tmp_path / "run") == tmp_path / "run"
    check_mat(scipy.io.loadmat(tmp_path / "run", appendmat=False, simplify_cells=True), run)
    folder = tmp_path / "folder"
    folder.mkdir()
    with pytest.raises(IsADirectoryError):
        run.to_mat(str(folder))
    assert not (tmp_path / "folder.mat").exists()


def test_a_python_controllers_run_says_so_in_its_files_and_figures(tmp_path):
    def hold_trim(t, x, history):
        return (0.0989, 0.0)

    flown = supercav.simulate(controller=hold_trim, **{"simulation.duration": 0.01})
    assert flown.controller == "python: test_a_python_controllers_run_says_so_in_its_files_and_figures.<locals>.hold_trim"
    assert str(loadmat(flown.to_mat(tmp_path / "run.mat"))["controller"]) == flown.controller
    assert read_h5(flown.to_hdf5(tmp_path / "run.h5"))["controller"] == flown.controller
    assert f"(flown by {flown.controller})" in supercav.plot.figure_title(flown, "Trajectory")


def read_h5(path):
    def read(node):
        if isinstance(node, h5py.Group):
            return {key: read(child) for key, child in node.items()}
        value = node[()]
        return value.decode() if isinstance(value, bytes) else value

    with h5py.File(path, "r") as file:
        return read(file)


def check_h5(tree, run):
    for name, column in run.trajectory.items():
        np.testing.assert_array_equal(tree["trajectory"][name], column, err_msg=name)
    assert tree["name"] == "paper" and tree["scenario_toml"] == run.scenario_toml
    assert tree["controller"] == "feedback_linearizing"
    assert tree["metrics"]["diverged"] is np.False_ and np.isnan(tree["metrics"]["diverged_at"])
    assert tree["metrics"]["valid"] is np.True_ and np.isnan(tree["metrics"]["invalid_at"])
    assert tree["metrics"]["max_abs_z_error"] == run.metrics["max_abs_z_error"]
    assert tree["scenario"]["actuator"]["max_deflection"] == 0.5
    assert tree["scenario"]["cavity"]["noise"]["seed"] == 1
    assert tree["units"]["metrics"]["max_abs_q"] == "rad/s"
    for name in ("start", "end", "mode"):
        np.testing.assert_array_equal(tree["planing_episodes"][name], run.planing_episodes[name], err_msg=name)


def test_cli_hdf5_reads_back_with_h5py(cli, tmp_path, run):
    check_h5(read_h5(cli_export(cli, tmp_path / "h5", "hdf5")), run)


def test_hdf5_groups_list_their_members_in_the_order_written(cli, tmp_path, run):
    # Trajectory columns as in trajectory.csv, metrics as in metrics.json, from both writers.
    for path in (cli_export(cli, tmp_path / "h5", "hdf5"), run.to_hdf5(tmp_path / "python.h5")):
        with h5py.File(path, "r") as file:
            assert list(file["trajectory"]) == list(run.trajectory), path
            assert list(file["metrics"]) == list(run.metrics), path


def test_to_hdf5_writes_the_same_tree(cli, tmp_path, run):
    python_tree = read_h5(run.to_hdf5(tmp_path / "python.h5"))
    check_h5(python_tree, run)
    engine_tree = read_h5(cli_export(cli, tmp_path / "h5", "hdf5"))
    assert python_tree.keys() == engine_tree.keys()
    assert python_tree["scenario"].keys() == engine_tree["scenario"].keys()
    assert python_tree["metrics"].keys() == engine_tree["metrics"].keys()
    for name, value in engine_tree["metrics"].items():
        np.testing.assert_equal(python_tree["metrics"][name], value, err_msg=name)  # NaN equals NaN


def test_bad_format_is_exit_2(cli, tmp_path):
    done = subprocess.run([cli, "simulate", "--format", "xlsx", "--out", str(tmp_path / "x")], capture_output=True,
                          text=True)
    assert done.returncode == 2
    assert done.stderr == "supercav: error: --format: xlsx: expected csv, mat or hdf5\n"
    assert not (tmp_path / "x").exists()


@pytest.mark.skipif(shutil.which("octave") is None, reason="octave is not installed")
def test_cli_mat_loads_in_octave(cli, tmp_path, run):
    path = cli_export(cli, tmp_path / "mat", "mat")
    script = (f"r = load('{path}'); printf('%s %d %.17g %.17g %d\\n', r.name, numel(r.trajectory.z), "
              "r.trajectory.z(end), r.scenario.actuator.max_deflection, r.metrics.diverged)")
    out = subprocess.run(["octave", "--no-gui", "--quiet", "--no-window-system", "--eval", script], check=True,
                         capture_output=True, text=True).stdout.split()
    assert out[:2] + out[3:] == ["paper", str(len(run.trajectory["z"])), "0.5", "0"]
    assert float(out[2]) == run.trajectory["z"][-1]  # 17 significant digits read back exactly
