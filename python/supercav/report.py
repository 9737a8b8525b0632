"""The report of the paper's studies, from the outputs of ``make report``.

    python3 -m supercav.report DATA_DIR --out out/report/report.md [--publish docs/results.md]

DATA_DIR holds what the ``report`` target of the Makefile writes:

    studies/<name>/results.csv, summary.json, sweep.toml   one folder per studies/<name>.toml
    trajectories/<name>/trajectory.csv                      single runs for the overlaid trajectories
    boundaries/<name>.args and .json, or .args and .err     boundary searches; .err when the bracket
                                                            did not bracket (exit code 2)

Each Markdown file gets its figures in a folder named after it (report.md ->
report/, results.md -> results/), linked relatively.

Every verdict in the findings table follows one rule: a paper statement is split
into parts, each part is checked against medians over the noise seeds, and the
finding is "yes" when every part holds, "no" when none does and "partly"
otherwise. Two medians count as different when they differ by more than
``SAME_WITHIN`` (10 %). The model is never adjusted to make a part hold.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from supercav import report_constraints, report_loop, study_plots
from supercav.quantities import quantity

#: Relative difference below which two medians count as the same.
SAME_WITHIN = 0.10

#: The delay study, and the runs of it that use the delay at all.
DELAY_STUDY, DELAY_KEY = "delay_error", "controller.delay_error"
COMPENSATED = {"controller.planing_compensation": True}

#: s: the climb, where the afterbody first planes; the noise cases differ only there and in the descent.
NOISE_WINDOW = (0.7, 1.6)


# ---- data -----------------------------------------------------------------------------


@dataclass
class Boundary:
    """A boundary search: its command-line arguments and either the JSON result or the error line."""

    args: list[str]
    result: dict | None
    error: str | None

    def arg(self, name: str) -> str:
        return self.args[self.args.index(name) + 1]


@dataclass
class Data:
    """Everything the report reads, loaded once."""

    tracking_limit: float
    studies: dict[str, pd.DataFrame] = field(default_factory=dict)
    trajectories: dict[str, pd.DataFrame] = field(default_factory=dict)
    boundaries: dict[str, Boundary] = field(default_factory=dict)
    scenario: dict = field(default_factory=dict)
    root: Path = Path(".")

    @classmethod
    def load(cls, root: Path, tracking_limit: float) -> Data:
        data = cls(tracking_limit, root=root)
        for folder in sorted((root / "studies").iterdir()):
            data.studies[folder.name] = pd.read_csv(folder / "results.csv")
        for folder in sorted((root / "trajectories").iterdir()):
            data.trajectories[folder.name] = pd.read_csv(folder / "trajectory.csv")
        for args_file in sorted((root / "boundaries").glob("*.args")):
            json_file, err_file = args_file.with_suffix(".json"), args_file.with_suffix(".err")
            result = json.loads(json_file.read_text()) if json_file.stat().st_size else None
            error = err_file.read_text().strip() if result is None else None
            data.boundaries[args_file.stem] = Boundary(shlex.split(args_file.read_text()), result, error)
        with open(root / "studies" / "monte_carlo" / "sweep.toml", "rb") as f:
            data.scenario = tomllib.load(f)["set"]
        return data

    def tracks(self, frame: pd.DataFrame) -> pd.Series:
        """The report's tracking criterion, the same as `supercav boundary`'s: a run
        that left the model's validity envelope does not track, whatever its error."""
        return ~frame["diverged"] & frame["valid"] & (frame["max_abs_z_error"] < self.tracking_limit)

    def valid_runs(self, study: str) -> str:
        """How many runs of `study` stayed inside the validity envelope, e.g. '80 of 100'."""
        frame = self.studies[study]
        return f"{int(frame['valid'].sum())} of {len(frame)}"

    def median(self, study: str, key: str, value: float, metric: str, where: dict | None = None) -> float:
        """Median of `metric` over the runs of `study` with `key` == `value` (and the `where` columns)."""
        frame = self.at(study, key, value, where)
        return float(frame[metric].median())

    def tracking_share(self, study: str, key: str, value: float, where: dict | None = None) -> float:
        """Share of those runs that track."""
        return float(self.tracks(self.at(study, key, value, where)).mean())

    def at(self, study: str, key: str, value: float, where: dict | None = None) -> pd.DataFrame:
        """The runs of `study` with `key` == `value` and the `where` columns; KeyError when there are none."""
        frame = self.studies[study]
        mask = frame[key] == value
        for column, wanted in (where or {}).items():
            mask &= frame[column] == wanted
        if not mask.any():
            raise KeyError(f"{study}: no runs with {key} = {value} {where or ''}")
        return frame[mask]


# ---- findings ---------------------------------------------------------------------------


@dataclass
class Part:
    """One checkable part of a paper statement."""

    claim: str
    holds: bool
    evidence: str


@dataclass
class Finding:
    """A paper finding, split into parts that are checked one by one."""

    number: str
    paper: str
    parts: list[Part]
    study: str  #: the study whose runs the parts are measured on

    @property
    def verdict(self) -> str:
        held = sum(p.holds for p in self.parts)
        return "yes" if held == len(self.parts) else "no" if held == 0 else "partly"


def mm(metres: float) -> str:
    return f"{metres * 1e3:.2f} mm"


def change(before: float, after: float) -> float:
    return after / before - 1.0


def percent(relative: float) -> str:
    return f"{relative * 100:+.0f} %"


def grows(before: float, after: float) -> bool:
    return change(before, after) > SAME_WITHIN


def shrinks(before: float, after: float) -> bool:
    return change(before, after) < -SAME_WITHIN


def share(fraction: float) -> str:
    return f"{fraction:.1%}"


def same(before: float, after: float) -> bool:
    return abs(change(before, after)) <= SAME_WITHIN


def finding_manoeuvre(d: Data) -> Finding:
    mc = d.studies["monte_carlo"]
    tracking = int(d.tracks(mc).sum())
    return Finding(
        "1",
        "The 17.5 m obstacle-avoidance manoeuvre is tracked, with the afterbody planing on the cavity wall.",
        [
            Part(
                "tracked",
                tracking == len(mc),
                f"{tracking} of {len(mc)} noise seeds track (max |z - z_ref| median "
                f"{mm(mc['max_abs_z_error'].median())}, worst {mm(mc['max_abs_z_error'].max())})",
            ),
            Part(
                "with planing episodes",
                bool((mc["planing_episodes"] >= 1).all()),
                f"every run planes: {mc['planing_fraction'].median():.0%} of the time in a median of "
                f"{mc['planing_episodes'].median():.0f} episodes, max immersion median {mm(mc['max_immersion'].median())}",
            ),
        ],
        study="monte_carlo",
    )


def finding_actuator(d: Data) -> Finding:
    study, key = "actuator_bandwidth", "actuator.bandwidth"
    values = sorted(d.studies[study][key].unique())
    nominal, fastest = 200.0, values[-1]
    share = d.tracking_share(study, key, nominal)
    failing = [v for v in values if v < nominal and d.tracking_share(study, key, v) < 0.9]
    boundary = d.boundaries["actuator_bandwidth"].result
    slower = (
        f"the boundary search puts the slowest stabilising actuator at {boundary['boundary']:.0f} rad/s "
        f"({boundary['boundary'] / (2 * math.pi):.0f} Hz); at {max(failing):.0f} rad/s and below fewer than 90 % "
        f"of the seeds track"
        if boundary and failing
        else "no slower bandwidth in the study loses tracking"
    )
    err = [d.median(study, key, v, "max_abs_z_error") for v in (nominal, fastest)]
    rms = [d.median(study, key, v, "rms_z_error") for v in (nominal, fastest)]
    return Finding(
        "2",
        "Actuators of about 30 Hz (200 rad/s) stabilise the vehicle; noticeably slower ones do not; faster ones "
        "perform better, with less oscillation.",
        [
            Part("200 rad/s stabilises", share >= 0.9, f"at 200 rad/s {share:.0%} of the seeds track"),
            Part("noticeably slower ones do not", bool(boundary and failing and boundary["boundary"] < nominal), slower),
            Part(
                "faster: better, less oscillation",
                shrinks(*err) and shrinks(*rms),
                f"from 200 to {fastest:.0f} rad/s the median max |z - z_ref| goes {mm(err[0])} -> {mm(err[1])} "
                f"and the rms error {mm(rms[0])} -> {mm(rms[1])}",
            ),
        ],
        study=study,
    )


def finding_delay_degrades(d: Data) -> Finding:
    study, key, compensated = DELAY_STUDY, DELAY_KEY, COMPENSATED
    metric = {
        v: {m: d.median(study, key, v, m, compensated) for m in ("max_abs_z_error", "max_immersion", "planing_fraction")}
        for v in (-0.2, 0.0, 0.2)
    }
    uncompensated = d.studies[study][~d.studies[study]["controller.planing_compensation"]]
    parts = []
    for m, claim in (
        ("max_abs_z_error", "oscillations grow"),
        ("max_immersion", "immersion deeper"),
        ("planing_fraction", "planing lasts longer"),
    ):
        exact, minus, plus = metric[0.0][m], metric[-0.2][m], metric[0.2][m]
        shown = share if m == "planing_fraction" else mm
        parts.append(
            Part(
                claim,
                grows(exact, minus) and grows(exact, plus),
                f"{quantity(m).label}: {shown(exact)} with the exact delay, "
                f"{shown(minus)} at -20 %, {shown(plus)} at +20 %",
            )
        )
    parts[0].evidence += (
        f" (without planing compensation: {mm(uncompensated['max_abs_z_error'].median())})"
    )
    return Finding(
        "3",
        "Imprecise knowledge of the delay degrades tracking: oscillations grow, the immersion gets deeper and "
        "lasts longer.",
        parts,
        study=study,
    )


def finding_delay_instability(d: Data) -> Finding:
    study, key, compensated = DELAY_STUDY, DELAY_KEY, COMPENSATED
    frame = d.studies[study]
    frame = frame[frame["controller.planing_compensation"]]
    parts = []
    for sign, name in ((1, "positive"), (-1, "negative")):
        values = sorted(v for v in frame[key].unique() if sign * v > 0)
        lost = [v for v in values if d.tracking_share(study, key, v, compensated) < 0.9]
        search = d.boundaries[f"delay_error_{name}"]
        searched = f"[{search.arg('--from')}, {search.arg('--to')}]"
        found = (
            f"boundary search on {searched}: {search.result['boundary']:+.3f}"
            if search.result
            else f"boundary search on {searched}: both ends track, no boundary"
        )
        first_lost = min(lost, key=abs) if lost else None
        parts.append(
            Part(
                f"unstable beyond about {sign * 20:+d} %",
                first_lost is not None and 0.1 <= abs(first_lost) <= 0.4,
                (f"first loss of tracking at {first_lost:+.0%}" if lost else
                 f"every run tracks up to {max(values, key=abs):+.0%}") + f"; {found}",
            )
        )
    return Finding("4", "The vehicle goes unstable when the delay error exceeds about 20 %.", parts, study=study)


def finding_noise_deflections(d: Data) -> Finding:
    study, key = "noise_amplitude", "cavity.noise.amplitude"
    parts = []
    for metric, name in (("max_abs_delta_f", "fin"), ("max_abs_delta_c", "cavitator")):
        base, high = d.median(study, key, 0.1, metric), d.median(study, key, 0.5, metric)
        parts.append(
            Part(
                f"{name} deflection more radical",
                grows(base, high),
                f"max |{name} deflection| {base:.3f} -> {high:.3f} rad ({percent(change(base, high))})",
            )
        )
    return Finding(
        "5", "Larger wall noise (gap within 50 % instead of 10 %) makes the actuator deflections more radical.", parts,
        study=study,
    )


def nominal_gap(d: Data) -> float:
    """Delta_0, m: the gap of the noise-free run, constant over it."""
    return float(d.trajectories["no_noise"]["gap"].iloc[0])


def depth_beyond_nominal_wall(d: Data, run: str) -> float:
    """Deepest excursion of the transom beyond the nominal wall, max(|e| - Delta_0), m, of a
    single run's record. The immersion metric is measured from the noisy wall instead, so a
    gap narrowed by the noise deepens it even when the body does not move."""
    trajectory = d.trajectories[run]
    return float((trajectory["offset"].abs() - nominal_gap(d)).max())


def noise_depth_increase(d: Data) -> float:
    """Increase of the median max immersion from 10 % to 50 % wall noise, m."""
    study, key = "noise_amplitude", "cavity.noise.amplitude"
    return d.median(study, key, 0.5, "max_immersion") - d.median(study, key, 0.1, "max_immersion")


def finding_noise_depth(d: Data) -> Finding:
    study, key = "noise_amplitude", "cavity.noise.amplitude"
    base, high = (d.median(study, key, a, "max_immersion") for a in (0.1, 0.5))
    wall = [depth_beyond_nominal_wall(d, run) for run in ("paper", "high_noise")]
    return Finding(
        "6",
        "Larger wall noise leaves the maximum planing depth the same.",
        [
            Part("same depth below the noisy wall", same(base, high),
                 f"max immersion {mm(base)} -> {mm(high)} ({percent(change(base, high))})"),
            Part("same depth beyond the nominal wall", same(*wall),
                 f"deepest excursion beyond the nominal wall (single runs, noise seed 1) {mm(wall[0])} -> "
                 f"{mm(wall[1])} ({percent(change(*wall))})"),
        ],
        study=study,
    )


def finding_slow_noise_depth(d: Data) -> Finding:
    study, key = "noise_bandwidth", "cavity.noise.bandwidth"
    imm = [d.median(study, key, w, "max_immersion") for w in (600.0, 60.0)]
    err = [d.median(study, key, w, "max_abs_z_error") for w in (600.0, 60.0)]
    return Finding(
        "7",
        "Slow wall noise (filter at 60 instead of 600 rad/s) leads to deeper planing and larger oscillations.",
        [
            Part("deeper planing", grows(*imm),
                 f"max immersion {mm(imm[0])} -> {mm(imm[1])} ({percent(change(*imm))}); beyond the nominal wall "
                 f"(single runs, noise seed 1) {mm(depth_beyond_nominal_wall(d, 'paper'))} -> "
                 f"{mm(depth_beyond_nominal_wall(d, 'slow_noise'))}"),
            Part("larger oscillations", grows(*err),
                 f"max |z - z_ref| {mm(err[0])} -> {mm(err[1])} ({percent(change(*err))})"),
        ],
        study=study,
    )


def finding_slow_noise_spikes(d: Data) -> Finding:
    study, key = "noise_bandwidth", "cavity.noise.bandwidth"
    parts = []
    for metric, name in (("max_abs_delta_f", "fin"), ("max_abs_delta_c", "cavitator")):
        fast, slow = (d.median(study, key, w, metric) for w in (600.0, 60.0))
        parts.append(
            Part(f"smaller {name} spikes", shrinks(fast, slow),
                 f"max |{name} deflection| {fast:.3f} -> {slow:.3f} rad ({percent(change(fast, slow))})")
        )
    return Finding(
        "8",
        "With slow wall noise the control signals change less rapidly and have smaller spikes "
        "(only the spikes are measured here).",
        parts,
        study=study,
    )


def finding_fast_noise(d: Data) -> Finding:
    study, key = "noise_bandwidth", "cavity.noise.bandwidth"
    fastest = max(d.studies[study][key].unique())
    quiet = d.median("noise_amplitude", "cavity.noise.amplitude", 0.0, "max_abs_z_error")
    base = d.median(study, key, 600.0, "max_abs_z_error")
    fast = d.median(study, key, fastest, "max_abs_z_error")
    sampling = 2 * math.pi / float(d.scenario.get("controller.sample_time", d.scenario["simulation.dt"]))
    excess = (fast - quiet) / (base - quiet)
    return Finding(
        "9",
        "Wall noise faster than the controller's sampling has no effect.",
        [
            Part(
                "no effect",
                excess < 0.2,
                f"at {fastest:.0f} rad/s (sampling at {sampling:.0f} rad/s) the median max |z - z_ref| is {mm(fast)}, "
                f"against {mm(quiet)} without noise and {mm(base)} at 600 rad/s: {excess:.0%} of the 600 rad/s effect "
                f"remains (counted as no effect below 20 %)",
            )
        ],
        study=study,
    )


def finding_amplitude_depth(d: Data) -> Finding:
    study, key = "maneuver_amplitude", "maneuver.amplitude"
    depth = {a: d.median(study, key, a, "max_immersion") for a in (15.0, 18.0, 20.0)}
    return Finding(
        "10",
        "The maximum planing depth grows with the manoeuvre amplitude (15, 18, 20 m).",
        [
            Part("15 -> 18 m", grows(depth[15.0], depth[18.0]), f"max immersion {mm(depth[15.0])} at 15 m, "
                 f"{mm(depth[18.0])} at 18 m"),
            Part("18 -> 20 m", grows(depth[18.0], depth[20.0]), f"{mm(depth[20.0])} at 20 m"),
        ],
        study=study,
    )


def finding_amplitude_controls(d: Data) -> Finding:
    study, key = "maneuver_amplitude", "maneuver.amplitude"
    fin = [d.median(study, key, a, "max_abs_delta_f") for a in (15.0, 20.0)]
    cav = [d.median(study, key, a, "max_abs_delta_c") for a in (15.0, 20.0)]
    return Finding(
        "11",
        "Across those amplitudes the fin deflection stays basically the same, while the cavitator deflection "
        "grows a little with the planing.",
        [
            Part("fin about the same", same(*fin), f"max |fin deflection| {fin[0]:.3f} -> {fin[1]:.3f} rad "
                 f"({percent(change(*fin))}) from 15 to 20 m"),
            Part("cavitator grows a little", change(*cav) > 0,
                 f"max |cavitator deflection| {cav[0]:.3f} -> {cav[1]:.3f} rad ({percent(change(*cav))})"),
        ],
        study=study,
    )


FINDINGS = (
    finding_manoeuvre,
    finding_actuator,
    finding_delay_degrades,
    finding_delay_instability,
    finding_noise_deflections,
    finding_noise_depth,
    finding_slow_noise_depth,
    finding_slow_noise_spikes,
    finding_fast_noise,
    finding_amplitude_depth,
    finding_amplitude_controls,
)


# ---- figures ----------------------------------------------------------------------------


def make_figures(d: Data) -> dict[str, plt.Figure]:
    """Every figure of the report by file stem."""
    delay = d.studies["delay_error"].copy()
    delay["controller.planing_compensation"] = delay["controller.planing_compensation"].map(
        {True: "on", False: "off"}
    )
    search = d.boundaries["actuator_bandwidth"].result
    figures = {} if search is None else {"actuator_bandwidth_boundary": study_plots.boundary_evaluations(search)}
    figures |= {
        "monte_carlo": study_plots.metric_distributions(
            d.studies["monte_carlo"], title="paper scenario over 1000 wall-noise seeds (dashed: median)"
        ),
        "actuator_bandwidth": study_plots.metric_panels(d.studies["actuator_bandwidth"], "actuator.bandwidth"),
        "delay_error": study_plots.metric_panels(delay, "controller.delay_error", hue="controller.planing_compensation"),
        "noise_amplitude": study_plots.metric_panels(d.studies["noise_amplitude"], "cavity.noise.amplitude"),
        "noise_bandwidth": study_plots.metric_panels(d.studies["noise_bandwidth"], "cavity.noise.bandwidth"),
        "maneuver_amplitude": study_plots.metric_panels(d.studies["maneuver_amplitude"], "maneuver.amplitude"),
        "noise_trajectories": study_plots.trajectory_overlay(
            {
                "high noise (50 %)": d.trajectories["high_noise"],
                "paper (10 %, 600 rad/s)": d.trajectories["paper"],
                "slow noise (60 rad/s)": d.trajectories["slow_noise"],
                "no noise": d.trajectories["no_noise"],
            },
            title="wall-noise cases during the first planing phase (paper Figs. 7 and 8)",
            window=NOISE_WINDOW,
        ),
        "amplitude_trajectories": study_plots.trajectory_overlay(
            {f"{a} m": d.trajectories[f"amplitude_{a}"] for a in (15, 18, 20)},
            title="15, 18 and 20 m manoeuvres (paper Fig. 9)",
        ),
    }
    figures.update(report_constraints.constraint_figures(d.root))
    return figures


# ---- Markdown ---------------------------------------------------------------------------


def validity_table(d: Data) -> str:
    """Per study: runs inside the validity envelope, and which check the others failed first."""
    rows = ["| study | valid runs | first check failed by the others |", "|---|---|---|"]
    for name, frame in d.studies.items():
        invalid = frame[~frame["valid"]]
        # "fin angle of attack 1.007 rad exceeds ..." -> "fin angle of attack"
        checks = invalid["invalid_reason"].str.extract(r"^([a-z ]+?) -?[0-9]")[0].value_counts()
        failed = ", ".join(f"{check} ({count})" for check, count in checks.items()) or "none"
        rows.append(f"| `{name}` | {int(frame['valid'].sum())} of {len(frame)} | {failed} |")
    return "\n".join(rows)


def findings_table(d: Data, findings: list[Finding]) -> str:
    def cell(text: str) -> str:
        return text.replace("|", "\\|")  # |z - z_ref| inside a table cell

    rows = ["| # | The paper states | This model gives | Valid runs | Reproduced |", "|---|---|---|---|---|"]
    for f in findings:
        evidence = "; ".join(f"{p.evidence} ({'holds' if p.holds else 'does not hold'})" for p in f.parts)
        rows.append(f"| {f.number} | {cell(f.paper)} | {cell(evidence)} | {d.valid_runs(f.study)} (`{f.study}`) "
                    f"| **{f.verdict}** |")
    return "\n".join(rows)


def differences(findings: list[Finding]) -> str:
    lines = []
    for f in findings:
        failed = [p for p in f.parts if not p.holds]
        if failed:
            lines.append(f"- **Finding {f.number}** ({f.verdict}): " + "; ".join(f"{p.claim}: {p.evidence}" for p in failed) + ".")
    return "\n".join(lines) if lines else "- None: every part of every finding holds."


def tracking_poles(scenario: dict) -> str:
    """Roots of s^2 + k111 s + k110 (depth) and s^2 + k221 s + k220 (pitch), e.g. '-200 and -300 rad/s'."""
    poles = []
    for k0, k1 in (("k110", "k111"), ("k220", "k221")):
        roots = np.roots([1.0, scenario[f"controller.gains.{k1}"], scenario[f"controller.gains.{k0}"]])
        poles.append(" / ".join(sorted({f"{r.real:.0f}" if abs(r.imag) < 1e-6 else f"{r:.0f}" for r in roots})))
    return f"{poles[0]} (depth) and {poles[1]} (pitch) rad/s"


def deflection_limit(scenario: dict) -> str:
    limit = scenario.get("actuator.max_deflection")
    return "no deflection limit" if limit is None else f"deflections limited to {limit:g} rad"


def delay_explanation(d: Data) -> str:
    """Why a small delay error already spoils the planing estimate: numbers from the scenario."""
    s = d.scenario
    tau = s["vehicle.L"] / s["vehicle.V"]
    # Peak climb rate of the smooth step 35u^4 - 84u^5 + 70u^6 - 20u^7: its slope peaks at u = 1/2 at 35/16.
    climb = s["maneuver.amplitude"] * 35.0 / 16.0 / s["maneuver.rise"]
    gap = nominal_gap(d)
    shift = climb * tau * 0.05
    delay = d.studies[DELAY_STUDY]
    uncompensated = delay[~delay["controller.planing_compensation"]]["max_abs_z_error"].median()
    return (
        f"The controller's planing estimate depends on the transom offset e = z + L theta - z(t - tau), "
        f"and a relative delay error shifts its z(t - tau) by about dz/dt * tau * delay_error. At the peak "
        f"climb rate of the manoeuvre ({climb:.1f} m/s) and tau = {tau * 1e3:.0f} ms, a 5 % error shifts the "
        f"estimated offset by {mm(shift)}, comparable to the nominal gap of {mm(gap)}: the estimate "
        f"is then mostly wrong, and the tracking error jumps to about the level of a controller without planing "
        f"compensation. Yet in this model the pole-placement loop (poles at {tracking_poles(s)}) rejects the "
        f"planing force as a bounded disturbance even with no compensation at all (median max |z - z_ref| "
        f"{mm(uncompensated)}), so a wrong compensation "
        f"cannot destabilise it either. This is a likely reason for the difference from the paper, not a "
        f"demonstrated one."
    )


def render(d: Data, findings: list[Finding], figure_dir: str, loop: report_loop.LoopReport | None = None) -> str:
    def figure(stem: str, caption: str) -> str:
        return f"![{caption}]({figure_dir}/{stem}.png)\n\n*{caption}*"

    loop_section = report_loop.section(loop, d.tracking_limit, figure, 7) + "\n" if loop else ""
    s = d.scenario
    bandwidth = d.boundaries["actuator_bandwidth"]
    runs = sum(len(frame) for frame in d.studies.values())
    verdicts = {v: sum(f.verdict == v for f in findings) for v in ("yes", "partly", "no")}
    return f"""# Results of the paper's studies

This page is generated by `make report` from the sweep files in `studies/` and
the boundary searches listed below ({runs} simulated runs in the sweeps). Every
number comes from those runs; the verdicts follow the fixed rule stated at the
end, and the model is never adjusted to agree with the paper. Of the
{len(findings)} findings, {verdicts['yes']} are reproduced, {verdicts['partly']}
partly and {verdicts['no']} not.

## Findings

{findings_table(d, findings)}

## Validity of the runs

Every run is checked at every step against the range in which the model's
equations hold (docs/model.md, "Validity envelope"); a run that leaves it
counts as not tracking, whatever its depth error. Per study:

{validity_table(d)}

In the paper's own scenario the runs that leave the envelope do so by a fin
angle of attack above 1 rad: the wall noise drives short spikes of the fin
command, and at those instants the linear fin lift is off by more than half.
The depth error of those runs stays small, so with `--allow-invalid` (the
depth rule alone) they would count as tracking.

## Setup

- Paper scenario (`scenarios/paper.toml`): the benchmark vehicle at
  {s['vehicle.V']:g} m/s climbs {s['maneuver.amplitude']:g} m and returns in
  {s['simulation.duration']:g} s; wall noise of +-{s['cavity.noise.amplitude']:.0%}
  of the gap through a {s['cavity.noise.bandwidth']:g} rad/s filter; actuators at
  {s['actuator.bandwidth']:g} rad/s; tracking poles at {tracking_poles(s)};
  RK4 with dt = {s['simulation.dt']:g} s; {deflection_limit(s)}.
- Each study varies one key of that scenario; every value is run on 20
  wall-noise seeds (each run draws its own). Lines are medians over the seeds,
  bands the min-max range.
- A run *tracks* when it does not diverge, stays inside the model's validity
  envelope (docs/model.md) and max |z - z_ref| stays below
  {d.tracking_limit * 100:g} cm. The "Valid runs" column counts the runs of a
  finding's study that stayed inside the envelope. In the boundary searches a value is *stable*
  when at least {float(bandwidth.arg('--stable-fraction')):.0%} of its
  {bandwidth.arg('--seeds')} seeds track.

## 1. The paper scenario over 1000 noise seeds

{figure("monte_carlo", "Distribution of every metric over 1000 wall-noise seeds of the paper scenario.")}

## 2. Actuator bandwidth

{figure("actuator_bandwidth", "Metrics against the actuator bandwidth (20 seeds per value).")}

{figure("actuator_bandwidth_boundary", "Boundary search on the actuator bandwidth: share of tracking seeds and median error at every evaluated value; grey: final bracket.") if d.boundaries["actuator_bandwidth"].result else ""}

{boundary_text(bandwidth)}

## 3. Error in the known delay

{figure("delay_error", "Metrics against the delay error, with the planing compensation on and off (off does not use the delay at all).")}

{boundary_text(d.boundaries['delay_error_positive'])}

{boundary_text(d.boundaries['delay_error_negative'])}

{delay_explanation(d)}

## 4. Wall noise: magnitude and filter

{figure("noise_amplitude", "Metrics against the noise amplitude (relative gap variation).")}

{figure("noise_bandwidth", "Metrics against the corner frequency of the noise filter.")}

{figure("noise_trajectories", "Single runs of the high-noise, paper, slow-noise and noise-free scenarios during the climb (0.7-1.6 s).")}

## 5. Manoeuvre amplitude

{figure("maneuver_amplitude", "Metrics against the manoeuvre amplitude.")}

{figure("amplitude_trajectories", "15, 18 and 20 m manoeuvres (noise seed 1).")}

{report_constraints.constraint_section(d.root, figure, 6)}

{loop_section}## Where the model differs from the paper

{differences(findings)}

The immersion metric is measured from the noisy wall, so a gap narrowed by
the noise deepens it even when the body stays put: from 10 % to 50 % noise the
wall's extreme comes (0.5 - 0.1) Delta_0 = {mm(0.4 * nominal_gap(d))} closer,
against a {mm(noise_depth_increase(d))} increase of the median max immersion in
finding 6. Measured from the nominal wall, the planing depth hardly changes with
the noise magnitude, as the paper says; both readings are in the table.

The fin deflections of this model reach about
{d.studies['monte_carlo']['max_abs_delta_f'].median():.2f} rad in the paper
scenario ({deflection_limit(s)}); the paper does not print its deflection
magnitudes, so they cannot be compared.

## The verdict rule

A paper statement is split into the parts listed in the table. Each part is
checked on medians over the noise seeds; two medians count as the same when
they differ by at most {SAME_WITHIN:.0%}, and a quantity *grows* (or *shrinks*)
when it changes by more than that. A finding is reproduced (**yes**) when every
part holds, **no** when none holds and **partly** otherwise. Oscillation is
measured by max |z - z_ref| (finding 2 also by the rms error), spikes by the
largest deflection. Three parts need their own rule: "unstable beyond about
20 %" holds for a sign when the first delay error of that sign at which fewer
than 90 % of the seeds track lies between 10 % and 40 %; "no effect" of fast
noise holds when less than 20 % of the extra error that 600 rad/s noise causes
over a noise-free run remains; "grows a little" holds for any increase.
"""


def boundary_text(b: Boundary) -> str:
    key, span = b.arg("--key"), f"[{b.arg('--from')}, {b.arg('--to')}]"
    command = "`supercav boundary " + " ".join(b.args) + "`"
    if b.result is None:
        return f"{command}: no boundary in {span}. The search reported: *{b.error.removeprefix('supercav: error: ')}*"
    stable, unstable = b.result["bracket"]
    return (
        f"{command}: {key} boundary at **{b.result['boundary']:.4g}** (stable at {stable:.4g}, "
        f"unstable at {unstable:.4g}; {len(b.result['evaluations'])} evaluations)."
    )


def write(d: Data, findings: list[Finding], figures: dict[str, plt.Figure], markdown: Path,
          loop: report_loop.LoopReport | None = None) -> None:
    """Writes `markdown` and its figures into the folder named after it."""
    figure_dir = markdown.with_suffix("")
    figure_dir.mkdir(parents=True, exist_ok=True)
    for stem, fig in figures.items():
        # No metadata: the same data give byte-identical images.
        fig.savefig(figure_dir / f"{stem}.png", dpi=110, metadata={"Software": None})
    markdown.write_text(render(d, findings, os.path.relpath(figure_dir, markdown.parent), loop))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("data", type=Path, help="folder written by `make report` (studies/, trajectories/, boundaries/)")
    parser.add_argument("--out", type=Path, required=True, help="Markdown file to write")
    parser.add_argument("--publish", type=Path, action="append", default=[], help="another copy, e.g. docs/results.md")
    parser.add_argument("--max-z-error", type=float, default=0.05, help="tracking limit on max |z - z_ref|, m")
    parser.add_argument("--scenarios", type=Path, default=Path("scenarios"), help="folder of the scenario files")
    args = parser.parse_args(argv)
    data = Data.load(args.data, args.max_z_error)
    findings = [f(data) for f in FINDINGS]
    figures = make_figures(data)
    loop = report_loop.LoopReport.load(args.data, args.scenarios)
    figures.update(loop.figures())
    for markdown in [args.out, *args.publish]:
        write(data, findings, figures, markdown, loop)
    for f in findings:
        print(f"finding {f.number}: {f.verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
