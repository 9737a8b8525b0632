"""supercav.report: the verdict rule, the tracking criterion and findings on small data folders."""

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import supercav
from supercav import report_constraints
from supercav import report_findings as rf
from supercav.quantities import all_quantities
from supercav.report_data import Boundary, Data

LIMIT = 0.05
KEY = "cavity.noise.amplitude"


# ---- the verdict rule ----------------------------------------------------------------------


def test_grows_shrinks_and_same_at_the_edges_of_same_within():
    assert rf.SAME_WITHIN == 0.10
    inside, outside = 1.0 + 0.0999, 1.0 + 0.1001
    assert rf.same(1.0, inside) and not rf.grows(1.0, inside) and not rf.shrinks(1.0, inside)
    assert rf.grows(1.0, outside) and not rf.same(1.0, outside)
    inside, outside = 1.0 - 0.0999, 1.0 - 0.1001
    assert rf.same(1.0, inside) and not rf.shrinks(1.0, inside) and not rf.grows(1.0, inside)
    assert rf.shrinks(1.0, outside) and not rf.same(1.0, outside)
    # Relative to the first value: 10 -> 11.5 grows by 15 %, 11.5 -> 10 shrinks by 13 %.
    assert rf.grows(10.0, 11.5) and rf.shrinks(11.5, 10.0)
    assert rf.change(4.0, 5.0) == 0.25


def finding(*holds):
    return rf.Finding("0", "a statement", [rf.Part(f"part {i}", h, "evidence") for i, h in enumerate(holds)], "study")


def test_verdict_is_yes_when_every_part_holds_no_when_none_partly_otherwise():
    assert finding(True).verdict == "yes"
    assert finding(True, True, True).verdict == "yes"
    assert finding(False).verdict == "no"
    assert finding(False, False).verdict == "no"
    assert finding(True, False).verdict == "partly"
    assert finding(False, True, True).verdict == "partly"


def test_verdict_of_parts_checked_just_inside_and_outside_same_within():
    just_more, just_same = 1.1001, 1.0999
    assert finding(rf.grows(1.0, just_more), rf.grows(1.0, just_more)).verdict == "yes"
    assert finding(rf.grows(1.0, just_more), rf.grows(1.0, just_same)).verdict == "partly"
    assert finding(rf.grows(1.0, just_same), rf.grows(1.0, just_same)).verdict == "no"
    assert finding(rf.same(1.0, just_same), rf.same(1.0, 1.0 / just_same)).verdict == "yes"


# ---- the tracking criterion --------------------------------------------------------------


def metric_rows(*changes: dict) -> pd.DataFrame:
    """Runs with every metric (zeros, a finished run) and the given changes."""
    metrics = [q.name for q in all_quantities() if q.kind == "metric"]
    base = dict.fromkeys(metrics, 0.0) | {"diverged": False, "diverged_at": float("nan"), "stop_reason": "",
                                          "valid": True, "invalid_at": float("nan"), "invalid_reason": ""}
    return pd.DataFrame([base | c for c in changes])


def test_tracks_needs_no_divergence_validity_and_an_error_strictly_below_the_limit():
    rows = metric_rows(
        {"max_abs_z_error": 0.01},
        {"max_abs_z_error": 0.049999},
        {"max_abs_z_error": LIMIT},  # at the limit: not below it
        {"max_abs_z_error": 0.2},
        {"max_abs_z_error": 0.01, "diverged": True, "diverged_at": 1.5},
        {"max_abs_z_error": 0.01, "valid": False, "invalid_at": 2.0, "invalid_reason": "immersion beyond R"},
    )
    expected = [True, True, False, False, False, False]
    assert list(supercav.tracks(rows, LIMIT)) == expected
    assert list(Data(LIMIT).tracks(rows)) == expected
    assert list(Data(0.3).tracks(rows)) == [True, True, True, True, False, False]
    assert list(supercav.tracks(rows, LIMIT, allow_invalid=True)) == [True, True, False, False, False, True]
    assert list(Data(LIMIT).tracks(rows).index) == list(rows.index)


def test_tracks_of_one_run_and_a_missing_metric():
    run = supercav.simulate(**{"simulation.duration": 0.3})
    assert list(supercav.tracks(run.metrics)) == [True]
    assert list(supercav.tracks(run)) == [True]
    with pytest.warns(supercav.RunWarning):
        diverged = supercav.simulate(**{"actuator.bandwidth": 20})
    assert list(supercav.tracks([run, diverged.metrics])) == [True, False]
    with pytest.raises(TypeError, match="tracks: runs must be metrics .* not int"):
        supercav.tracks(3)
    partial = {k: v for k, v in run.metrics.items() if k != "valid"}
    for runs in ([run.metrics, partial], [partial, run.metrics]):
        with pytest.raises(ValueError, match="tracks: run [01] has no metric 'valid'"):
            supercav.tracks(runs)
    assert supercav.tracks([]).shape == (0,)
    with pytest.raises(supercav.InputError, match="tracks: no column 'max_abs_z_error'"):
        supercav.tracks(metric_rows({}).drop(columns="max_abs_z_error"))
    for limit in (-1.0, 0.0, math.nan, math.inf, 10**400):
        with pytest.raises(supercav.InputError, match=r"^tracks: max_z_error must be a finite number of metres > 0"):
            supercav.tracks(run, limit)
    with pytest.raises(TypeError, match=r"^tracks: max_z_error must be a number of metres, not str$"):
        supercav.tracks(run, "0.05")
    with pytest.raises(TypeError, match=r"^tracks: allow_invalid must be True or False, not 'no'$"):
        supercav.tracks(run, allow_invalid="no")


def test_tracking_equals_the_engines_verdicts_in_a_boundary_search(cli):
    # Short runs before the first planing: 40 rad/s actuators diverge, 200 rad/s track
    # to 0.03 mm and 120 rad/s miss the 0.05 mm limit without diverging.
    limit = "5e-5"
    out = subprocess.run([cli, "boundary", "--key", "actuator.bandwidth", "--from", "40", "--to", "200", "--tol", "80",
                          "--seeds", "3", "--stable-fraction", "0.5", "--max-z-error", limit,
                          "--set", "simulation.duration=0.8", "--json"],
                         check=True, capture_output=True, text=True).stdout
    evaluations = json.loads(out)["evaluations"]
    runs = pd.concat([pd.DataFrame(e["metrics"]) for e in evaluations], ignore_index=True)
    tracked = Data(float(limit)).tracks(runs)
    assert runs["diverged"].any() and tracked.any()
    assert (~runs["diverged"] & ~tracked).any()
    first = 0
    for e in evaluations:
        count = len(e["metrics"])
        assert tracked.iloc[first:first + count].mean() == pytest.approx(e["tracking_fraction"])
        first += count


def test_tracking_poles_are_the_roots_of_both_loops():
    poles = supercav.tracking_poles()  # paper gains: (s + 200)^2 and (s + 300)^2
    np.testing.assert_allclose(poles["depth"], [-200, -200], atol=1e-9)
    np.testing.assert_allclose(poles["pitch"], [-300, -300], atol=1e-9)
    poles = supercav.tracking_poles(**{"controller.gains.k110": 5.0, "controller.gains.k111": 2.0})
    np.testing.assert_allclose(poles["depth"], [-1 - 2j, -1 + 2j], atol=1e-12)


# ---- one finding end to end ----------------------------------------------------------------


def noise_data(fin_growth: float, cavitator_growth: float) -> Data:
    """Deflections at the paper's 10 % and the high-noise case's 50 %: three seeds each,
    medians 0.2 and 0.1 rad at 10 %, grown by the given factors at 50 %."""
    rows = []
    for amplitude, fin, cavitator in ((0.1, 0.2, 0.1), (0.5, 0.2 * fin_growth, 0.1 * cavitator_growth)):
        for spread in (0.9, 1.0, 1.3):
            rows.append({KEY: amplitude, "max_abs_delta_f": fin * spread, "max_abs_delta_c": cavitator * spread})
    # 0.0 and 0.8 in the grid too: the compared values are the nominal and the case's, not the ends.
    rows += [{KEY: a, "max_abs_delta_f": 9.0, "max_abs_delta_c": 9.0} for a in (0.0, 0.8)]
    return Data(LIMIT, studies={"noise_amplitude": pd.DataFrame(rows)},
                sweeps={"noise_amplitude": {"set": {KEY: 0.1}, "grid": {KEY: [0.0, 0.1, 0.5, 0.8]}}},
                cases={"high_noise": {KEY: 0.5}})


def test_noise_deflections_grown_30_percent_are_reproduced_and_5_percent_are_not():
    grown = rf.finding_noise_deflections(noise_data(1.3, 1.3))
    assert grown.verdict == "yes"
    assert grown.parts[0].evidence == "max |fin deflection| 0.200 -> 0.260 rad (+30 %)"
    assert grown.parts[1].evidence == "max |cavitator deflection| 0.100 -> 0.130 rad (+30 %)"
    assert rf.finding_noise_deflections(noise_data(1.05, 1.05)).verdict == "no"
    mixed = rf.finding_noise_deflections(noise_data(1.3, 1.05))
    assert mixed.verdict == "partly" and [p.holds for p in mixed.parts] == [True, False]


def test_a_grid_without_the_scenarios_value_is_named():
    data = noise_data(1.3, 1.3)
    data.sweeps["noise_amplitude"]["grid"][KEY] = [0.0, 0.5]
    with pytest.raises(KeyError, match=r"studies/noise_amplitude: the grid of cavity.noise.amplitude lacks .* 0.1"):
        rf.finding_noise_deflections(data)


def delay_data(share_at_exact: float) -> Data:
    """A delay study on -0.4 .. 0.4 (five seeds each, compensated) where the exact delay tracks on
    `share_at_exact` of its seeds and every other value on none; searches that found no boundary."""
    rows = []
    for error in (-0.4, -0.2, 0.0, 0.2, 0.4):
        tracking = round(5 * share_at_exact) if error == 0.0 else 0
        for seed in range(5):
            rows.append({rf.DELAY_KEY: error, "controller.planing_compensation": True,
                         "max_abs_z_error": 0.001 if seed < tracking else 0.2})
    study = metric_rows(*rows)
    args = "--key controller.delay_error --from 0 --to {} --seeds 5 --stable-fraction 0.9"
    error = ("supercav: error: <paper scenario>: controller.delay_error: --from 0 and --to {} are both unstable "
             "(tracking fractions 0.6 and 0); they do not bracket a boundary")
    boundaries = {f"delay_error_{name}": Boundary(args.format(to).split(), None, error.format(to))
                  for name, to in (("positive", 0.5), ("negative", -0.5))}
    grid = {rf.DELAY_KEY: [-0.4, -0.2, 0.0, 0.2, 0.4]}
    return Data(LIMIT, studies={rf.DELAY_STUDY: study},
                sweeps={rf.DELAY_STUDY: {"set": {rf.DELAY_KEY: 0.0}, "grid": grid}}, boundaries=boundaries)


def test_a_delay_search_without_a_boundary_says_why():
    finding = rf.finding_delay_instability(delay_data(0.6))
    assert finding.parts[0].evidence == (
        "the exact delay itself tracks on only 60% of the seeds, below 90%, so no loss is the error's; "
        "first loss of tracking at +20%; boundary search on [0, 0.5]: no boundary, --from 0 and --to 0.5 are both "
        "unstable (tracking fractions 0.6 and 0); they do not bracket a boundary")
    assert finding.parts[1].evidence.endswith("no boundary, --from 0 and --to -0.5 are both unstable "
                                              "(tracking fractions 0.6 and 0); they do not bracket a boundary")
    # A loss at +-20 % is the paper's claim only when the exact delay tracks.
    assert [p.holds for p in finding.parts] == [False, False]
    assert [p.holds for p in rf.finding_delay_instability(delay_data(1.0)).parts] == [True, True]


def actuator_data(study_share: float, monte_carlo_share: float) -> Data:
    """The bandwidth study at 100 and 200 rad/s (20 seeds) and a Monte Carlo at 200 rad/s (100 seeds)."""
    def runs(value, count, share):
        return [{"actuator.bandwidth": value, "max_abs_z_error": 0.001 if i < round(count * share) else 0.2}
                for i in range(count)]
    study = metric_rows(*runs(100.0, 20, 0.0), *runs(200.0, 20, study_share))
    args = "--key actuator.bandwidth --from 40 --to 400 --seeds 20 --stable-fraction 0.9".split()
    monte_carlo = metric_rows(*runs(200.0, 100, monte_carlo_share))
    return Data(LIMIT, studies={"actuator_bandwidth": study, "monte_carlo": monte_carlo},
                sweeps={"actuator_bandwidth": {"set": {"actuator.bandwidth": 200.0},
                                               "grid": {"actuator.bandwidth": [100.0, 200.0]}},
                        "monte_carlo": {"set": {"actuator.bandwidth": 200.0}}},
                boundaries={"actuator_bandwidth": Boundary(args, {"boundary": 150.0}, None)})


def test_the_nominal_bandwidth_is_judged_on_the_monte_carlos_seeds():
    lucky = rf.finding_actuator(actuator_data(0.95, 0.78)).parts[0]
    assert not lucky.holds
    assert lucky.evidence == "at 200 rad/s 95% of the study's 20 seeds track, 78.0% of the Monte Carlo's 100"
    assert rf.finding_actuator(actuator_data(0.85, 0.95)).parts[0].holds


@pytest.fixture(scope="module")
def data_folder(cli, tmp_path_factory):
    """A data folder like `make report`'s, from short runs: a Monte Carlo study, a noise
    study on 0.1, 0.3 and 0.6, and a high-noise case at 0.3."""
    root = tmp_path_factory.mktemp("report")
    short = {"simulation.duration": 0.8}
    studies = {
        "monte_carlo": {"set": short, "monte_carlo": {"runs": 2, "seed": 1, "cavity.noise.seed": "per-run"}},
        "noise_amplitude": {"set": short, "grid": {KEY: [0.1, 0.3, 0.6]},
                            "monte_carlo": {"runs": 3, "seed": 1, "cavity.noise.seed": "per-run"}},
    }
    for name, spec in studies.items():
        path = root / f"{name}.toml"
        path.write_text(supercav.sweeps.sweep_document(spec))
        subprocess.run([cli, "sweep", str(path), "--out", str(root / "studies" / name)], check=True,
                       capture_output=True)
    subprocess.run([cli, "simulate", "--set", f"{KEY}=0.3", "--set", "simulation.duration=0.8",
                    "--out", str(root / "trajectories" / "high_noise")], check=True, capture_output=True)
    (root / "boundaries").mkdir()
    return root


def test_noise_deflections_compare_the_values_of_the_sweep_and_case_files(data_folder):
    data = Data.load(data_folder, LIMIT)
    assert data.grid("noise_amplitude", KEY) == [0.1, 0.3, 0.6]
    assert data.seeds("noise_amplitude") == 3 and data.seeds("monte_carlo") == 2
    assert rf.high_noise(data) == (0.1, 0.3)
    results = pd.read_csv(data_folder / "studies" / "noise_amplitude" / "results.csv")
    medians = results.groupby(KEY)[["max_abs_delta_f", "max_abs_delta_c"]].median()
    f = rf.finding_noise_deflections(data)
    for part, metric in zip(f.parts, ("max_abs_delta_f", "max_abs_delta_c")):
        base, high = medians.loc[0.1, metric], medians.loc[0.3, metric]
        assert f"{base:.3f} -> {high:.3f} rad" in part.evidence
        assert part.holds == (high / base - 1 > 0.1)


def test_constraint_section_reads_seeds_limits_and_duration_from_the_runs(cli, source_dir, tmp_path):
    # The two trajectory runs as `make report` writes them, shortened: the text
    # must follow their scenario files, not the study's values at the time of writing.
    for controller, folder in report_constraints.TRAJECTORIES.items():
        subprocess.run([cli, "simulate", str(source_dir / "scenarios" / "constrained.toml"),
                        "--set", f"controller.type={controller}", "--set", "actuator.max_deflection=0.35",
                        "--set", "actuator.max_rate=12", "--set", "simulation.duration=0.2",
                        "--out", str(tmp_path / "trajectories" / folder)], check=True, capture_output=True)
    scenario = report_constraints.trajectory_scenario(tmp_path)
    assert report_constraints.limits_text(scenario) == "+-20 deg (0.35 rad) and 12 rad/s, noise seed 1"
    assert scenario["simulation"]["duration"] == 0.2
    results = pd.DataFrame({report_constraints.CONTROLLER: ["receding_horizon"] * 5,
                            report_constraints.RATE: [10.0] * 5, report_constraints.LIMIT: [0.2] * 3 + [0.3] * 2})
    assert report_constraints.seeds_per_point(results) == "2-3 seeds per point"
    assert report_constraints.seeds_per_point(results.iloc[:3]) == "3 seeds per point"
    study = tmp_path / "studies" / report_constraints.STUDY
    study.mkdir(parents=True)
    results.assign(diverged=False, max_abs_z_error=1e-3, max_immersion=0.02, clamped_fraction=0.0).to_csv(
        study / "results.csv", index=False)
    section = report_constraints.constraint_section(tmp_path, lambda stem, caption: f"[{stem}: {caption}]", 7)
    assert "(0.2 s, divergence only beyond 20 m of depth error)" in section
    assert "2-3 seeds per point" in section
    assert "At +-20 deg (0.35 rad) and 12 rad/s, noise seed 1:" in section
    # Runs that disagree are refused rather than described by one of them.
    subprocess.run([cli, "simulate", str(source_dir / "scenarios" / "constrained.toml"), "--set", "simulation.duration=0.2",
                    "--out", str(tmp_path / "trajectories" / report_constraints.TRAJECTORIES["receding_horizon"]),
                    "--force"], check=True, capture_output=True)
    with pytest.raises(ValueError, match="differ in limits, seed or duration"):
        report_constraints.trajectory_scenario(tmp_path)


def test_a_folder_that_is_not_report_data_is_refused_in_one_line(tmp_path):
    (tmp_path / "studies").mkdir()
    done = subprocess.run([sys.executable, "-m", "supercav.report", str(tmp_path), "--out", str(tmp_path / "r.md")],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr == f"supercav.report: error: {tmp_path}: has no studies/monte_carlo/, trajectories/, " \
                          "boundaries/: give the folder `make report` writes\n"
    assert not (tmp_path / "r.md").exists()
