"""The report of the paper's studies, from the outputs of ``make report``.

    python3 -m supercav.report DATA_DIR --out out/report/report.md [--publish docs/results.md]

DATA_DIR holds what the ``report`` target of the Makefile writes (report_data
lists it): the studies' results and resolved sweep files, single runs and
boundary searches. The findings and their verdict rule are in report_findings;
this module draws the figures and writes the Markdown.

Each Markdown file gets its figures in a folder named after it (report.md ->
report/, results.md -> results/), linked relatively.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import matplotlib.pyplot as plt

from supercav import report_constraints, report_loop, study_plots
from supercav.report_data import Boundary, Data, poles_text
from supercav.report_findings import (
    ABOUT, DELAY_KEY, DELAY_STUDY, FINDINGS, NO_EFFECT_BELOW, PAPER_DELAY_ERROR, SAME_WITHIN, Finding, amplitude_cases,
    high_noise, mm, nominal_gap, noise_depth_increase, slow_noise,
)

#: s: the climb, where the afterbody first planes; the noise cases differ only there and in the descent.
NOISE_WINDOW = (0.7, 1.6)

#: The studies that vary one key of the paper scenario.
PAPER_STUDIES = ("actuator_bandwidth", "delay_error", "noise_amplitude", "noise_bandwidth", "maneuver_amplitude")


def whole_percent(fraction: float) -> str:
    """0.5 -> '50 %'."""
    return f"{fraction * 100:g} %"


def listed(values: list[str]) -> str:
    """['15', '18', '20'] -> '15, 18 and 20'."""
    return values[0] if len(values) == 1 else ", ".join(values[:-1]) + " and " + values[-1]


def amplitudes_text(d: Data) -> str:
    """The single runs' manoeuvre amplitudes, e.g. '15, 18 and 20'."""
    return listed([f"{a:g}" for a in amplitude_cases(d).values()])


def seeds_per_value(d: Data) -> str:
    """The seeds per grid value of the paper's one-key studies, e.g. '20' (or '20 or 50')."""
    counts = sorted({d.seeds(study) for study in PAPER_STUDIES})
    return " or ".join(str(c) for c in counts)


# ---- figures ----------------------------------------------------------------------------


def make_figures(d: Data) -> dict[str, plt.Figure]:
    """Every figure of the report by file stem."""
    (amplitude, noisy), (corner, slow) = high_noise(d), slow_noise(d)
    delay = d.studies["delay_error"].copy()
    delay["controller.planing_compensation"] = delay["controller.planing_compensation"].map(
        {True: "on", False: "off"}
    )
    search = d.boundaries["actuator_bandwidth"].result
    figures = {} if search is None else {"actuator_bandwidth_boundary": study_plots.boundary_evaluations(search)}
    figures |= {
        "monte_carlo": study_plots.metric_distributions(
            d.studies["monte_carlo"], title=f"paper scenario over {d.seeds('monte_carlo')} wall-noise seeds (dashed: median)"
        ),
        "actuator_bandwidth": study_plots.metric_panels(d.studies["actuator_bandwidth"], "actuator.bandwidth"),
        "delay_error": study_plots.metric_panels(delay, "controller.delay_error", hue="controller.planing_compensation"),
        "noise_amplitude": study_plots.metric_panels(d.studies["noise_amplitude"], "cavity.noise.amplitude"),
        "noise_bandwidth": study_plots.metric_panels(d.studies["noise_bandwidth"], "cavity.noise.bandwidth"),
        "maneuver_amplitude": study_plots.metric_panels(d.studies["maneuver_amplitude"], "maneuver.amplitude"),
        "noise_trajectories": study_plots.trajectory_overlay(
            {
                f"high noise ({whole_percent(noisy)})": d.trajectories["high_noise"],
                f"paper ({whole_percent(amplitude)}, {corner:g} rad/s)": d.trajectories["paper"],
                f"slow noise ({slow:g} rad/s)": d.trajectories["slow_noise"],
                "no noise": d.trajectories["no_noise"],
            },
            title="wall-noise cases during the first planing phase (paper Figs. 7 and 8)",
            window=NOISE_WINDOW,
        ),
        "amplitude_trajectories": study_plots.trajectory_overlay(
            {f"{a:g} m": d.trajectories[name] for name, a in amplitude_cases(d).items()},
            title=f"{amplitudes_text(d)} m manoeuvres (paper Fig. 9)",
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
    step = min(abs(v) for v in d.grid(DELAY_STUDY, DELAY_KEY) if v != 0)  # the smallest error studied
    shift = climb * tau * step
    delay = d.studies[DELAY_STUDY]
    uncompensated = delay[~delay["controller.planing_compensation"]]["max_abs_z_error"].median()
    return (
        f"The controller's planing estimate depends on the transom offset e = z + L theta - z(t - tau), "
        f"and a relative delay error shifts its z(t - tau) by about dz/dt * tau * delay_error. At the peak "
        f"climb rate of the manoeuvre ({climb:.1f} m/s) and tau = {tau * 1e3:.0f} ms, a {whole_percent(step)} error shifts the "
        f"estimated offset by {mm(shift)}, comparable to the nominal gap of {mm(gap)}: the estimate "
        f"is then mostly wrong, and the tracking error jumps to about the level of a controller without planing "
        f"compensation. Yet in this model the pole-placement loop (poles at {poles_text(s)}) rejects the "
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
    (amplitude, noisy), (corner, _) = high_noise(d), slow_noise(d)
    low, high = (factor * PAPER_DELAY_ERROR for factor in ABOUT)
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
  {s['actuator.bandwidth']:g} rad/s; tracking poles at {poles_text(s)};
  RK4 with dt = {s['simulation.dt']:g} s; {deflection_limit(s)}.
- Each study varies one key of that scenario; every value is run on {seeds_per_value(d)}
  wall-noise seeds (each run draws its own). Lines are medians over the seeds,
  bands the min-max range.
- A run *tracks* when it does not diverge, stays inside the model's validity
  envelope (docs/model.md) and max |z - z_ref| stays below
  {d.tracking_limit * 100:g} cm. The "Valid runs" column counts the runs of a
  finding's study that stayed inside the envelope. In the boundary searches a value is *stable*
  when at least {bandwidth.stable_fraction:.0%} of its
  {bandwidth.arg('--seeds')} seeds track.

## 1. The paper scenario over {d.seeds('monte_carlo')} noise seeds

{figure("monte_carlo", f"Distribution of every metric over {d.seeds('monte_carlo')} wall-noise seeds of the paper scenario.")}

## 2. Actuator bandwidth

{figure("actuator_bandwidth", f"Metrics against the actuator bandwidth ({d.seeds('actuator_bandwidth')} seeds per value).")}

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

{figure("noise_trajectories", f"Single runs of the high-noise, paper, slow-noise and noise-free scenarios during the climb ({NOISE_WINDOW[0]:g}-{NOISE_WINDOW[1]:g} s).")}

## 5. Manoeuvre amplitude

{figure("maneuver_amplitude", "Metrics against the manoeuvre amplitude.")}

{figure("amplitude_trajectories", f"{amplitudes_text(d)} m manoeuvres (noise seed 1).")}

{report_constraints.constraint_section(d.root, figure, 6)}

{loop_section}## Where the model differs from the paper

{differences(findings)}

The immersion metric is measured from the noisy wall, so a gap narrowed by
the noise deepens it even when the body stays put: from {whole_percent(amplitude)} to {whole_percent(noisy)} noise the
wall's extreme comes ({noisy:g} - {amplitude:g}) Delta_0 = {mm((noisy - amplitude) * nominal_gap(d))} closer,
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
{whole_percent(PAPER_DELAY_ERROR)}" holds for a sign when the first delay error of that sign at which fewer
than {whole_percent(bandwidth.stable_fraction)} of the seeds track lies between {whole_percent(low)} and {whole_percent(high)}; "no effect" of fast
noise holds when less than {whole_percent(NO_EFFECT_BELOW)} of the extra error that {corner:g} rad/s noise causes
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
    missing = [part for part in ("studies/monte_carlo", "trajectories", "boundaries") if not (args.data / part).is_dir()]
    if missing:
        parser.exit(2, f"supercav.report: error: {args.data}: has no {', '.join(f'{m}/' for m in missing)}: "
                       f"give the folder `make report` writes\n")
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
