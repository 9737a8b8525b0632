"""supercav.sweep: the command line's rows, locally and on a Dask cluster."""

import subprocess
import types

import pandas as pd
import pytest

import supercav

SWEEP = {
    "set": {"simulation.duration": 1.2, "maneuver.amplitude": 20.0},
    "grid": {"actuator.bandwidth": [60, 200], "controller.delay_error": {"from": -0.2, "to": 0.2, "count": 3}},
    "monte_carlo": {"runs": 3, "seed": 5, "cavity.noise.seed": "per-run",
                    "cavity.noise.amplitude": {"uniform": [0.05, 0.2]}},
}


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "study.toml"
    path.write_text(supercav.sweeps.sweep_document(SWEEP))
    return path


def test_local_sweep_has_the_rows_of_the_command_line(cli, sweep_file, tmp_path):
    out = tmp_path / "out"
    subprocess.run([cli, "sweep", str(sweep_file), "--out", str(out)], check=True, capture_output=True)
    from_cli = pd.read_csv(out / "results.csv")
    local = supercav.sweep(sweep_file)
    assert len(local) == 2 * 3 * 3
    assert local["diverged"].any() and not local["diverged"].all()  # 60 rad/s actuators fail
    pd.testing.assert_frame_equal(local, from_cli, check_dtype=False)


def test_a_dict_spec_is_the_same_sweep_as_its_file(sweep_file):
    pd.testing.assert_frame_equal(supercav.sweep(SWEEP), supercav.sweep(sweep_file))


def test_thread_count_does_not_change_the_rows(sweep_file):
    pd.testing.assert_frame_equal(supercav.sweep(sweep_file, jobs=1), supercav.sweep(sweep_file, jobs=2))


def test_a_chunk_past_the_last_run_is_refused(sweep_file):
    text = sweep_file.read_text()
    last = supercav.sweeps.run_chunk(text, str(sweep_file), str(sweep_file.parent), [], 17, 1)
    assert [row[0] for row in last] == [17]
    with pytest.raises(IndexError, match=r"^run_batch: 2 runs from run 17 reach past the sweep's 18 runs$"):
        supercav.sweeps.run_chunk(text, str(sweep_file), str(sweep_file.parent), [], 17, 2)


def test_overrides_take_precedence_over_the_file(sweep_file):
    rows = supercav.sweep(sweep_file, **{"simulation.duration": 0.3})
    assert (rows["simulated_time"] <= 0.3 + 1e-12).all()


def test_sweep_on_a_local_cluster_equals_the_local_sweep_row_for_row(sweep_file):
    distributed = pytest.importorskip("distributed")
    local = supercav.sweep(sweep_file)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        on_cluster = supercav.sweep(sweep_file, client=client, chunk_size=4)
    pd.testing.assert_frame_equal(on_cluster, local)


def test_jobs_is_refused_with_a_client(sweep_file):
    # Refused before the client is used: a stand-in with a Client's scheduler_info will do.
    client = types.SimpleNamespace(scheduler_info=lambda: {"workers": {"w": {}}})
    for jobs in (0, 2):
        with pytest.raises(supercav.InputError) as error:
            supercav.sweep(sweep_file, client=client, jobs=jobs)
        assert str(error.value) == (f"supercav.sweep: jobs={jobs} and client= cannot both be given: jobs is the "
                                    "number of threads of a local sweep, while the client's runs use its workers' "
                                    "threads")


def test_bad_sweep_input_raises_value_error(tmp_path):
    bad = dict(SWEEP, grid={"actuator.bandwith": [100]})
    with pytest.raises(ValueError) as error:
        supercav.sweep(bad)
    assert str(error.value) == ("supercav.sweep spec dict: actuator.bandwith: unknown key in [grid]: not a scenario key; "
                                "did you mean actuator.bandwidth?")
    with pytest.raises(ValueError) as error:
        supercav.sweep(SWEEP, **{"actuator.bandwith": 100})
    assert str(error.value) == ("supercav.sweep keyword argument: actuator.bandwith: unknown key; "
                                "did you mean actuator.bandwidth?")
    with pytest.raises(ValueError, match=r"no/such\.toml: file: cannot be opened"):
        supercav.sweep("no/such.toml")
    with pytest.raises(TypeError, match=r"client must be a dask\.distributed\.Client, not int \(the number of thr"):
        supercav.sweep(SWEEP, 2)
    with pytest.raises(ValueError, match=r"jobs must be a whole number of threads, 0 for all cores, not -1"):
        supercav.sweep(SWEEP, jobs=-1)
    with pytest.raises(ValueError, match=r"chunk_size must be a whole number of runs, at least 1, not 0"):
        supercav.sweep(SWEEP, chunk_size=0)
    # bool is an Integral: True must not pass as one thread or one run.
    with pytest.raises(ValueError, match=r"jobs must be a whole number of threads, 0 for all cores, not True$"):
        supercav.sweep(SWEEP, jobs=True)
    with pytest.raises(ValueError, match=r"chunk_size must be a whole number of runs, at least 1, not True$"):
        supercav.sweep(SWEEP, chunk_size=True)
    with pytest.raises(TypeError, match=r"^supercav\.sweep: progress must be True, False or None \(on a terminal or "
                                        r"in a notebook\), not 'no'$"):
        supercav.sweep(SWEEP, progress="no")
    with pytest.raises(TypeError, match=r"controller: a function is not a scenario value"):
        supercav.sweep(SWEEP, controller=lambda t, x, h: (0.1, 0.03))
    with pytest.raises(TypeError, match=r"^supercav\.sweep: spec must be a sweep file's path or a dict, not int$"):
        supercav.sweep(5)
    with pytest.raises(supercav.InputError, match=r": file: is a folder, not a TOML file$"):
        supercav.sweep(tmp_path)


def test_none_in_a_sweep_dict_leaves_the_key_to_the_base():
    with_none = supercav.sweep(dict(SWEEP, set=dict(SWEEP.get("set", {}), **{"actuator.max_deflection": None})))
    pd.testing.assert_frame_equal(with_none, supercav.sweep(SWEEP))


def test_numpy_arrays_are_grid_axes(sweep_file):
    import numpy as np

    grid = dict(SWEEP["grid"], **{"actuator.bandwidth": np.array([60, 200])})
    assert supercav.sweep(dict(SWEEP, grid=grid), jobs=1).equals(supercav.sweep(sweep_file, jobs=1))


def test_batched_sweep_rows_equal_their_single_runs_bit_for_bit():
    # The module is the LTO link that users run: its sweep advances same-shape
    # runs in the widest lanes the processor has (diverging, planing and free
    # ones in one batch here, 20 runs so that the last batch is partly filled),
    # and every metric must equal the single run's exactly.
    spec = {"set": {"simulation.duration": 1.0},
            "grid": {"simulation.max_depth_error": [5.0, 2e-4], "cavity.Rc": [0.0525, 0.3]},
            "monte_carlo": {"runs": 5, "seed": 11, "cavity.noise.seed": "per-run",
                            "cavity.noise.amplitude": {"uniform": [0.05, 0.9]}}}
    rows = supercav.sweep(spec)
    assert rows["diverged"].any() and (rows["planing_fraction"] > 0).any() and (rows["planing_fraction"] == 0).any()
    keys = ["simulation.max_depth_error", "cavity.Rc", "cavity.noise.seed", "cavity.noise.amplitude"]
    for _, row in rows.iterrows():
        single = supercav.simulate(**{"simulation.duration": 1.0},
                                   **{key: row[key] for key in keys}).metrics
        for name, value in single.items():
            if isinstance(value, str) or value is None:
                continue
            assert float(row[name]) == float(value), (row["run"], name)


def test_a_swept_key_no_run_reads_warns():
    spec = {"set": {"simulation.duration": 0.05}, "grid": {"controller.receding_horizon.horizon": [0.1, 0.2]}}
    with pytest.warns(UserWarning, match=r'controller\.receding_horizon\.horizon: has no effect: only '
                                         r'controller\.type = "receding_horizon" reads it'):
        rows = supercav.sweep(spec)
    assert len(rows) == 2
