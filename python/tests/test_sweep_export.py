"""supercav sweep --format hdf5: results.h5 read back with h5py against results.csv."""

import subprocess

import h5py
import numpy as np
import pandas as pd
import pytest

SWEEP = """
[set]
"simulation.duration" = 0.8
"controller.type" = "feedback_linearizing"

[grid]
"actuator.bandwidth" = [20, 200]
"controller.planing_compensation" = [true, false]

[monte_carlo]
runs = 2
seed = 3
"cavity.noise.seed" = "per-run"
"""


@pytest.fixture(scope="module")
def sweep_folder(cli, tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    (folder / "study.toml").write_text(SWEEP)
    subprocess.run([cli, "sweep", str(folder / "study.toml"), "--format", "hdf5", "--trajectories", "--jobs", "2",
                    "--out", str(folder / "out")], check=True, capture_output=True)
    return folder / "out"


def test_results_h5_holds_the_csv_columns_typed(sweep_folder):
    csv = pd.read_csv(sweep_folder / "results.csv", float_precision="round_trip")
    with h5py.File(sweep_folder / "results.h5", "r") as file:
        results = file["results"]
        assert list(results) == list(csv.columns)  # in the file's order, which h5py lists
        assert len(results) == len(csv.columns)
        for name in csv.columns:
            values = results[name][()]
            assert values.shape == (len(csv),), name
            if name in ("stop_reason", "invalid_reason"):
                assert h5py.check_string_dtype(results[name].dtype) is not None, name
                texts = [v.decode() for v in values]
                np.testing.assert_array_equal(texts, csv[name].fillna("").to_numpy(), err_msg=name)
            elif csv[name].dtype == bool:
                assert values.dtype == np.bool_, name
                np.testing.assert_array_equal(values, csv[name].to_numpy(), err_msg=name)
            else:
                kind = "i" if name in ("run", "seed", "planing_episodes", "cavity.noise.seed") else "f"
                assert values.dtype.kind == kind and values.dtype.itemsize == 8, name
                np.testing.assert_array_equal(values, csv[name].to_numpy(), err_msg=name)
        assert file["units"]["actuator.bandwidth"][()].decode() == "rad/s"
        assert file["units"]["max_abs_z_error"][()].decode() == "m"
        assert file["sweep_toml"][()].decode() == (sweep_folder / "sweep.toml").read_text()
    assert csv["diverged"].any() and not csv["diverged"].all()


def test_each_run_group_holds_its_trajectory_with_the_row_metrics(sweep_folder):
    csv = pd.read_csv(sweep_folder / "results.csv", float_precision="round_trip")
    with h5py.File(sweep_folder / "results.h5", "r") as file:
        runs = file["runs"]
        assert list(runs) == [f"run_{i}" for i in range(len(csv))]
        for i, row in csv.iterrows():
            run = runs[f"run_{i}"]
            for metric in ("max_abs_z_error", "rms_z_error", "planing_episodes", "simulated_time"):
                assert run["metrics"][metric][()] == row[metric], (i, metric)
            assert bool(run["metrics"]["diverged"][()]) == row["diverged"]
            t = run["trajectory"]["t"][()]
            assert t[-1] == row["simulated_time"] or row["diverged"]
            assert len(run["planing_episodes"]["start"]) == row["planing_episodes"]
            assert run["scenario"]["actuator"]["bandwidth"][()] == row["actuator.bandwidth"]


@pytest.mark.parametrize("arguments, message", [
    (["--format", "mat"], "--format: mat: expected csv or hdf5 (a sweep writes no .mat)"),
    (["--trajectories"], "--trajectories: csv: needs --format hdf5"),
])
def test_bad_export_options_are_refused_before_any_run(cli, tmp_path, arguments, message):
    (tmp_path / "study.toml").write_text(SWEEP)
    done = subprocess.run([cli, "sweep", str(tmp_path / "study.toml"), *arguments, "--out", str(tmp_path / "out")],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr == f"supercav: error: {message}\n"
    assert not (tmp_path / "out").exists()
