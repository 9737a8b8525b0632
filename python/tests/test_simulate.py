"""supercav.simulate against the command line, overrides, errors and threads."""

import json
import subprocess
import threading
import warnings

import numpy as np
import pytest

import supercav

SHORT = {"simulation.duration": 0.6}


def run_cli(cli, tmp_path, *args):
    out = tmp_path / "run"
    subprocess.run([cli, "simulate", *args, "--out", str(out)], check=True, capture_output=True)
    table = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    metrics = json.loads((out / "metrics.json").read_text())
    return table, metrics, (out / "scenario.toml").read_text()


def test_python_and_cli_agree_on_trajectory_and_metrics(cli, tmp_path):
    table, metrics, resolved = run_cli(cli, tmp_path, "--set", "simulation.duration=0.6",
                                       "--set", "controller.delay_error=0.1")
    run = supercav.simulate(**SHORT, **{"controller.delay_error": 0.1})
    assert list(run.trajectory) == list(table.dtype.names)
    for name in table.dtype.names:
        # The CSV holds the shortest round-trip text of each double: exact.
        np.testing.assert_array_equal(run.trajectory[name], table[name], err_msg=name)
    assert run.metrics == metrics
    assert run.scenario_toml == resolved


def test_a_scenario_file_runs_like_on_the_command_line(cli, tmp_path, source_dir):
    path = source_dir / "scenarios" / "high_noise.toml"
    table, metrics, _ = run_cli(cli, tmp_path, str(path), "--set", "simulation.duration=0.6")
    run = supercav.simulate(path, **SHORT)
    assert run.name == "high_noise"
    np.testing.assert_array_equal(run.trajectory["gap"], table["gap"])
    assert run.metrics == metrics


def test_a_dict_names_its_run_with_the_name_key(tmp_path):
    assert supercav.simulate({"maneuver": {"amplitude": 15}}, **SHORT).name == "paper"  # the base's
    run = supercav.simulate({"name": "fifteen", "maneuver": {"amplitude": 15}}, **SHORT)
    assert run.name == "fifteen"
    # The resolved scenario keeps the name, so a saved run runs again under it.
    saved = tmp_path / "scenario.toml"
    saved.write_text(run.scenario_toml)
    assert supercav.simulate(saved).name == "fifteen"


def test_a_dict_name_beyond_the_basic_plane_is_the_name_a_file_gives(tmp_path):
    # An emoji: JSON's ASCII escapes spell it as two surrogates, which TOML refuses.
    file = tmp_path / "emoji.toml"
    file.write_text('name = "x\U0001F600"\n', encoding="utf-8")
    assert supercav.simulate({"name": "x\U0001F600"}, **SHORT).name == supercav.simulate(file, **SHORT).name
    # DEL is refused as a name's control character, not as TOML text.
    with pytest.raises(ValueError, match=r"^supercav\.simulate scenario dict: name: expected the run's name"):
        supercav.simulate({"name": "x\x7f"})
    # A lone surrogate reaches the engine escaped, which refuses it.
    with pytest.raises(supercav.InputError, match=r"unicode surrogates"):
        supercav.simulate({"name": "x\ud800"})


def test_a_dict_key_that_is_not_a_bare_toml_key_is_named_as_the_user_wrote_it():
    with pytest.raises(supercav.InputError, match=r"^supercav\.simulate scenario dict: veh icle\.m: unknown key"):
        supercav.simulate({"veh icle": {"m": 1.0}})
    with pytest.raises(supercav.InputError, match=r"^supercav\.sweep spec dict: my set: unknown key"):
        supercav.sweep({"my set": {"vehicle.m": 1.0}})


def test_dotted_and_nested_overrides_are_the_same(source_dir):
    dotted = supercav.simulate(**SHORT, **{"maneuver.amplitude": 15, "cavity.noise.seed": 4})
    nested = supercav.simulate(simulation={"duration": 0.6}, maneuver={"amplitude": 15.0}, cavity={"noise": {"seed": 4}})
    assert dotted.scenario == nested.scenario
    assert dotted.scenario["maneuver"]["amplitude"] == 15.0
    np.testing.assert_array_equal(dotted.trajectory["z"], nested.trajectory["z"])
    assert dotted.scenario != supercav.simulate(**SHORT).scenario


def test_a_dict_and_keyword_arguments_are_the_same_run():
    # The trap of a dict that silently started from the model's defaults.
    as_dict = supercav.simulate({"cavity": {"noise": {"amplitude": 0.2}}})
    as_keywords = supercav.simulate(cavity={"noise": {"amplitude": 0.2}})
    assert as_dict.scenario == as_keywords.scenario
    assert as_dict.metrics == as_keywords.metrics
    assert as_dict.metrics["planing_fraction"] == pytest.approx(0.286, abs=1e-3)
    assert supercav.simulate(**{"cavity": {"noise": {"amplitude": 0.2}}}).metrics == as_dict.metrics


def test_base_defaults_starts_from_the_model_defaults(tmp_path):
    run = supercav.resolve_scenario({"base": "defaults", "simulation": {"duration": 0.2}})
    assert run["maneuver"]["pitch_alignment"] == 1.0 and run["cavity"]["noise"]["amplitude"] == 0.0
    assert supercav.resolve_scenario()["maneuver"]["pitch_alignment"] == 0.9
    (tmp_path / "slow.toml").write_text('base = "defaults"\n[actuator]\nbandwidth = 150.0\n')
    (tmp_path / "slower.toml").write_text('base = "slow.toml"\n[maneuver]\namplitude = 10.0\n')
    chained = supercav.resolve_scenario(tmp_path / "slower.toml")
    assert chained["actuator"]["bandwidth"] == 150.0 and chained["maneuver"]["amplitude"] == 10.0
    assert chained["maneuver"]["pitch_alignment"] == 1.0


def test_a_bandwidth_that_reads_as_hertz_warns():
    with pytest.warns(UserWarning, match=r"actuator\.bandwidth: 30 rad/s \(4\.77 Hz\).*30 Hz would be 188\.5"):
        supercav.resolve_scenario(**{"actuator.bandwidth": 30})


def test_trajectory_arrays_are_numpy_columns_without_extra_copies():
    run = supercav.simulate(**SHORT)
    z = run.trajectory["z"]
    assert isinstance(z, np.ndarray) and z.dtype == np.float64
    assert z.base is not None  # a view of the engine's buffer
    assert len(z) == len(run.trajectory["t"]) == 6000 // 10 + 1  # 0.6 s in 1e-4 s steps, every 10th
    assert run.to_dataframe().shape == (len(z), len(supercav.api._supercav.trajectory_columns()))


KEYWORD = "supercav.simulate keyword argument"


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"vehicle.V": -75}, f"{KEYWORD}: vehicle.V: must be > 0, got -75"),
        ({"vehicle.speed": 3}, f"{KEYWORD}: vehicle.speed: unknown key; `supercav keys` lists every key"),
        ({"actuator.bandwith": 1}, f"{KEYWORD}: actuator.bandwith: unknown key; did you mean actuator.bandwidth?"),
        ({"actuator": {"bandwith": 1}}, f"{KEYWORD}: actuator.bandwith: unknown key; did you mean actuator.bandwidth?"),
        ({"noise.amplitude": 0.2}, f"{KEYWORD}: noise.amplitude: unknown key; did you mean cavity.noise.amplitude?"),
        ({"controller.planing_compensation": 1},
         f"{KEYWORD}: controller.planing_compensation: expected true or false, got 1"),
        ({"vehicle.L": float("nan")}, f"{KEYWORD}: vehicle.L: must be finite, got nan"),
        ({"vehicle.L": "long"}, f"{KEYWORD}: vehicle.L: expected a number, got \"long\""),
        ({"actuator.bandwidth": "30Hz"}, f"{KEYWORD}: actuator.bandwidth: expected a number, got \"30Hz\": give the "
         "number alone, in rad/s (30Hz would be 188.5)"),
        ({"controller": {"delay_error": "20%"}}, f"{KEYWORD}: controller.delay_error: expected a number, got \"20%\": "
         "give the number alone, without a unit (20% would be 0.2)"),
        ({"cavity": {"Rc": 0.05}}, f"{KEYWORD}: cavity.Rc: Rc = 0.05 m must exceed the body radius R = 0.0508 m"),
        ({"vehicle.V": 1e8}, f"{KEYWORD}: vehicle.V: "
         "conflicts with simulation.dt: must not exceed the cavity delay tau = L/V = 1.8e-08 s, got 0.0001"),
        ({"vehicle.n": 1e-12}, f"{KEYWORD}: vehicle.n: 1e-12 makes the decoupling matrix M^-1 B_wq singular, so the "
         "inversion controller is undefined"),
    ],
)
def test_bad_keyword_arguments_are_named_as_keyword_arguments(overrides, message):
    with pytest.raises(ValueError) as error:
        supercav.simulate(**overrides)
    assert str(error.value) == message


def test_each_function_names_itself_and_the_argument():
    with pytest.raises(supercav.InputError) as error:
        supercav.resolve_scenario(**{"actuator.bandwith": 1})
    assert isinstance(error.value, ValueError)
    assert str(error.value) == ("supercav.resolve_scenario keyword argument: actuator.bandwith: unknown key; "
                                "did you mean actuator.bandwidth?")
    with pytest.raises(ValueError) as error:
        supercav.simulate({"actuator": {"bandwith": 1}})
    assert str(error.value) == ("supercav.simulate scenario dict: actuator.bandwith: unknown key; "
                                "did you mean actuator.bandwidth?")


def test_bad_files_and_dicts_name_their_source(tmp_path):
    with pytest.raises(ValueError, match=r"^no/such\.toml: file: cannot be opened for reading: No such file or directory$"):
        supercav.simulate("no/such.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nV = = 1\n")
    with pytest.raises(ValueError, match=r"bad\.toml: line 2: "):
        supercav.simulate(bad)
    with pytest.raises(ValueError) as error:
        supercav.simulate({"vehicle": {"speed": 1}})
    assert str(error.value) == "supercav.simulate scenario dict: vehicle.speed: unknown key; `supercav keys` lists every key"
    for wrong in (5, b"scenarios/paper.toml"):
        with pytest.raises(TypeError, match=r"^supercav\.simulate: scenario must be a TOML file's path, a dict or None, "
                                            f"not {type(wrong).__name__}$"):
            supercav.simulate(wrong)


def test_a_key_given_nested_and_dotted_is_refused_whichever_comes_first():
    for scenario in ({"actuator": {"bandwidth": 150}, "actuator.bandwidth": 300},
                     {"actuator.bandwidth": 300, "actuator": {"bandwidth": 150}}):
        with pytest.raises(ValueError) as error:
            supercav.simulate(scenario)
        assert str(error.value) == ("supercav.simulate scenario dict: actuator.bandwidth: is given twice (a nested "
                                    "and a dotted spelling name the same key)")
    with pytest.raises(ValueError, match=r"^supercav\.simulate keyword argument: actuator\.bandwidth: is given twice"):
        supercav.simulate(actuator={"bandwidth": 150}, **{"actuator.bandwidth": 300})


def test_a_diverged_run_is_a_result():
    with pytest.warns(supercav.RunWarning, match=r"run 'paper' diverged at t = \d\.\d+ s"):
        run = supercav.simulate(**{"actuator.bandwidth": 20})
    assert run.metrics["diverged"] is True
    assert 0 < run.metrics["diverged_at"] < 4


def test_a_run_outside_the_validity_envelope_warns_as_the_command_line_does(cli, tmp_path):
    sets = {"actuator.bandwidth": 141}
    with pytest.warns(supercav.RunWarning) as caught:
        run = supercav.simulate(**sets)
    assert run.metrics["valid"] is False and run.metrics["diverged"] is False
    done = subprocess.run([cli, "simulate", "--set", "actuator.bandwidth=141", "--out", str(tmp_path / "run")],
                          check=True, capture_output=True, text=True)
    assert [f"supercav: warning: {w.message}\n" for w in caught] == done.stderr.splitlines(keepends=True)
    assert "validity envelope" in str(caught[0].message) and run.metrics["invalid_reason"] in str(caught[0].message)


def test_a_valid_run_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run = supercav.simulate(**SHORT)
    assert run.metrics["valid"] is True and run.metrics["invalid_at"] is None


def test_a_resolved_scenario_runs_again():
    first = supercav.simulate(**SHORT, **{"cavity.noise.amplitude": 0.2})
    assert first.scenario["cavity"]["Rc"] is None  # unset: the model computes it
    again = supercav.simulate(first.scenario)
    assert again.scenario == first.scenario and again.metrics == first.metrics
    np.testing.assert_array_equal(again.trajectory["z"], first.trajectory["z"])
    with pytest.raises(ValueError) as error:
        supercav.simulate(**{"cavity.Rc": None})
    assert str(error.value) == ("supercav.simulate keyword argument: cavity.Rc: None cannot be set; "
                                "leave the key out to keep the base's value")


def test_a_controller_dict_overrides_the_controller_section():
    as_dict = supercav.simulate(controller={"delay_error": 0.2}, **SHORT)
    dotted = supercav.simulate(**SHORT, **{"controller.delay_error": 0.2})
    assert as_dict.scenario == dotted.scenario and as_dict.scenario["controller"]["delay_error"] == 0.2
    assert as_dict.metrics == dotted.metrics
    with pytest.raises(TypeError, match=r"controller must be a function .* or a dict of \[controller\] keys.*not str"):
        supercav.simulate(controller="receding_horizon")


def test_numpy_values_are_scenario_values():
    numpy_bool = supercav.resolve_scenario(**{"controller.planing_compensation": np.False_})
    assert numpy_bool["controller"]["planing_compensation"] is False
    assert supercav.resolve_scenario(**{"actuator.bandwidth": np.float32(150)})["actuator"]["bandwidth"] == 150.0


def test_threads_run_simulations_in_parallel_with_the_gil_released():
    long_run = {"simulation.duration": 60.0, "output.decimate": 1000}
    results = {}
    worker = threading.Thread(target=lambda: results.setdefault("run", supercav.simulate(**long_run)))
    worker.start()
    # While the engine runs (about 0.1 s), this thread keeps executing Python;
    # with the GIL held it could not run at all until the engine returned.
    progress = 0
    while worker.is_alive():
        progress += 1
    worker.join()
    assert progress > 1000
    sequential = supercav.simulate(**long_run)
    np.testing.assert_array_equal(results["run"].trajectory["z"], sequential.trajectory["z"])


def test_concurrent_runs_match_sequential_ones():
    seeds = [1, 2, 3, 4]
    sequential = [supercav.simulate(**SHORT, **{"cavity.noise.seed": s}).metrics for s in seeds]
    parallel = [None] * len(seeds)

    def work(i):
        parallel[i] = supercav.simulate(**SHORT, **{"cavity.noise.seed": seeds[i]}).metrics

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(seeds))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert parallel == sequential
