"""supercav.analyze is the command line's --json, with numpy arrays."""

import json
import subprocess

import numpy as np
import pytest

import supercav


def cli_json(cli, *args):
    return json.loads(subprocess.run([cli, "analyze", "--json", *args], check=True, capture_output=True).stdout)


def same(python_value, json_value):
    if isinstance(python_value, np.ndarray):
        if python_value.dtype.kind == "c":
            return np.array_equal(python_value, [complex(re, im) for re, im in json_value])
        return np.array_equal(python_value, np.array(json_value, dtype=float))
    if isinstance(python_value, dict):
        return python_value.keys() == json_value.keys() and all(same(python_value[k], json_value[k]) for k in json_value)
    if isinstance(python_value, list):
        return len(python_value) == len(json_value) and all(map(same, python_value, json_value))
    return python_value == json_value


def equal(a, b):
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(map(equal, a, b))
    return a == b


def test_analyze_equals_the_cli_json(cli):
    report = supercav.analyze(**{"discrete.T": 0.01})
    assert same(report, cli_json(cli, "--set", "discrete.T=0.01"))
    assert report["discrete"]["T"] == 0.01


def test_matrices_are_arrays_and_the_paper_claims_come_out():
    report = supercav.analyze()
    assert report["A"].shape == (4, 4) and report["B"].shape == (4, 2)
    assert report["A"].dtype == np.float64 and report["open_loop_eigenvalues"].dtype == np.complex128
    # A 1-row matrix stays 2-D: the engine says what is a matrix, not the shape of a list.
    assert report["planing_loop"]["gradient"]["now"].shape == (1, 4)
    np.testing.assert_allclose(np.sort(report["closed_loop_eigenvalues"].real), [-300, -300, -200, -200], atol=1e-3)
    assert report["relative_degree"] == {"free": [2, 2], "bottom_planing": [2, 2], "top_planing": [2, 2]}
    for zero_dynamics in report["discrete"]["zero_dynamics"]:
        assert zero_dynamics["Q"].shape == (3, 1)
        assert zero_dynamics["pq_controllable"] is True


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match=r"^supercav\.analyze keyword argument: discrete\.T: must be > 0, got 0$"):
        supercav.analyze(**{"discrete.T": 0})


def test_an_override_the_analysis_does_not_read_warns():
    with pytest.warns(UserWarning, match=r"^maneuver.amplitude: has no effect on the analysis: only a run reads it$"):
        with_amplitude = supercav.analyze(**{"maneuver.amplitude": 30.0})
    assert equal(with_amplitude, supercav.analyze())


def test_loop_and_planing_loop_come_with_complex_roots():
    report = supercav.analyze()
    loop = report["loop"]
    assert loop["discrete"] and loop["stable"]
    assert loop["eigenvalues"].dtype.kind == "c" and np.all(np.abs(loop["eigenvalues"]) < 1.0)
    assert set(loop["margins"]) == {"fin", "cavitator"}
    assert loop["boundaries"]["bandwidth"]["down"]["value"] < 200.0
    assert 200.0 < loop["boundaries"]["cavitator_bandwidth"]["up"]["value"] < 250.0
    planing = report["planing_loop"]
    assert planing["roots"].dtype.kind == "c"
    assert planing["spectral_abscissa"] == pytest.approx(planing["roots"][0].real)
    assert len(planing["chart"]) == 136


def test_bode_matches_the_cli_file_and_plots(cli, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import supercav.plot

    path = tmp_path / "bode.csv"
    subprocess.run([cli, "analyze", "--no-planing-chart", "--bode", str(path)], check=True, capture_output=True)
    response = supercav.bode()
    assert response["frequency_rad_s"][-1] == pytest.approx(np.pi / 1e-4)
    from_file = np.loadtxt(path, delimiter=",", skiprows=1)
    assert list(response) == open(path).readline().strip().split(",")
    for i, column in enumerate(response.values()):
        assert column.dtype == np.float64 and column.shape == (len(from_file),)
        np.testing.assert_allclose(column, from_file[:, i], rtol=1e-8, atol=1e-12)
    assert len(supercav.plot.bode(path).axes) == 2
    assert len(supercav.plot.bode(response).axes) == 2
