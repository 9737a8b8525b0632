"""The paper's findings, each split into parts checked on the runs of ``make report``.

Every verdict follows one rule: a paper statement is split into parts, each part
is checked against medians over the noise seeds, and the finding is "yes" when
every part holds, "no" when none does and "partly" otherwise. Two medians count
as different when they differ by more than ``SAME_WITHIN`` (10 %). The model is
never adjusted to make a part hold.

The values compared come from the data (report_data): a study's nominal value
from the scenario it varies, the other side from the paper's single cases
(high noise, slow noise, the manoeuvre amplitudes) or, for the delay, from the
grid values nearest the paper's +-20 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from supercav.quantities import quantity
from supercav.report_data import Data

#: Relative difference below which two medians count as the same.
SAME_WITHIN = 0.10

#: The delay study, and the runs of it that use the delay at all.
DELAY_STUDY, DELAY_KEY = "delay_error", "controller.delay_error"
COMPENSATED = {"controller.planing_compensation": True}
#: The relative delay error beyond which the paper reports instability ("about 20 %").
PAPER_DELAY_ERROR = 0.2
#: "About" PAPER_DELAY_ERROR: the first loss of tracking within these factors of it.
ABOUT = (0.5, 2.0)

#: Fast noise has "no effect" when less than this share of the nominal noise's extra error remains.
NO_EFFECT_BELOW = 0.2

NOISE_AMPLITUDE = ("noise_amplitude", "cavity.noise.amplitude")
NOISE_BANDWIDTH = ("noise_bandwidth", "cavity.noise.bandwidth")
AMPLITUDE = ("maneuver_amplitude", "maneuver.amplitude")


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


# ---- the rule and the numbers' wording --------------------------------------------------


def change(before: float, after: float) -> float:
    return after / before - 1.0


def grows(before: float, after: float) -> bool:
    return change(before, after) > SAME_WITHIN


def shrinks(before: float, after: float) -> bool:
    return change(before, after) < -SAME_WITHIN


def same(before: float, after: float) -> bool:
    return abs(change(before, after)) <= SAME_WITHIN


def mm(metres: float) -> str:
    return f"{metres * 1e3:.2f} mm"


def percent(relative: float) -> str:
    return f"{relative * 100:+.0f} %"


def share(fraction: float) -> str:
    return f"{fraction:.1%}"


# ---- the compared values -----------------------------------------------------------------


def high_noise(d: Data) -> tuple[float, float]:
    """(nominal, high) noise amplitude: the paper scenario's and the high-noise case's."""
    study, key = NOISE_AMPLITUDE
    return d.nominal(study, key), d.nearest(study, key, d.case("high_noise", key))


def slow_noise(d: Data) -> tuple[float, float]:
    """(nominal, slow) noise filter corner, rad/s: the paper scenario's and the slow-noise case's."""
    study, key = NOISE_BANDWIDTH
    return d.nominal(study, key), d.nearest(study, key, d.case("slow_noise", key))


def amplitude_cases(d: Data) -> dict[str, float]:
    """The manoeuvre amplitude, m, of each single run trajectories/amplitude_*, ascending."""
    key = AMPLITUDE[1]
    runs = {name: d.case(name, key) for name in d.cases if name.startswith("amplitude_")}
    return dict(sorted(runs.items(), key=lambda item: item[1]))


def delay_errors(d: Data) -> tuple[float, float, float]:
    """(nominal, minus, plus): the exact delay and the grid values nearest -+ PAPER_DELAY_ERROR."""
    return (d.nominal(DELAY_STUDY, DELAY_KEY), d.nearest(DELAY_STUDY, DELAY_KEY, -PAPER_DELAY_ERROR),
            d.nearest(DELAY_STUDY, DELAY_KEY, PAPER_DELAY_ERROR))


# ---- the findings --------------------------------------------------------------------------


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


def _nominal_bandwidth_part(d: Data, study: str, key: str, nominal: float, tracking: float, stable: float) -> Part:
    """Whether the nominal bandwidth stabilises: judged on the Monte Carlo's 1000 seeds when it flies that
    bandwidth (the study's 20 seeds alone leave the share uncertain by about +-10 %)."""
    claim = f"{nominal:g} rad/s stabilises"
    evidence = f"at {nominal:g} rad/s {tracking:.0%} of the study's {len(d.at(study, key, nominal))} seeds track"
    mc = d.studies.get("monte_carlo")
    if mc is None or d.sweeps["monte_carlo"]["set"].get(key) != nominal:
        return Part(claim, tracking >= stable, evidence)
    share = float(d.tracks(mc).mean())
    return Part(claim, share >= stable, f"{evidence}, {share:.1%} of the Monte Carlo's {len(mc)}")


def finding_actuator(d: Data) -> Finding:
    study, key = "actuator_bandwidth", "actuator.bandwidth"
    values = d.grid(study, key)
    nominal, fastest = d.nominal(study, key), values[-1]
    search = d.boundaries["actuator_bandwidth"]
    stable = search.stable_fraction
    tracking = d.tracking_share(study, key, nominal)
    failing = [v for v in values if v < nominal and d.tracking_share(study, key, v) < stable]
    boundary = search.result
    slower = (
        f"the boundary search puts the slowest actuator that tracks (no divergence, inside the validity envelope) "
        f"at {boundary['boundary']:.0f} rad/s ({boundary['boundary'] / (2 * math.pi):.0f} Hz); "
        f"at {max(failing):.0f} rad/s and below fewer than "
        f"{stable * 100:g} % of the seeds track"
        if boundary and failing
        else "no slower bandwidth in the study loses tracking"
    )
    err = d.medians(study, key, (nominal, fastest), "max_abs_z_error")
    rms = d.medians(study, key, (nominal, fastest), "rms_z_error")
    return Finding(
        "2",
        "Actuators of about 30 Hz (200 rad/s) stabilise the vehicle; noticeably slower ones do not; faster ones "
        "perform better, with less oscillation.",
        [
            _nominal_bandwidth_part(d, study, key, nominal, tracking, stable),
            Part("noticeably slower ones do not", bool(boundary and failing and boundary["boundary"] < nominal), slower),
            Part(
                "faster: better, less oscillation",
                shrinks(*err) and shrinks(*rms),
                f"from {nominal:g} to {fastest:.0f} rad/s the median max |z - z_ref| goes {mm(err[0])} -> {mm(err[1])} "
                f"and the rms error {mm(rms[0])} -> {mm(rms[1])}",
            ),
        ],
        study=study,
    )


def finding_delay_degrades(d: Data) -> Finding:
    study, key, compensated = DELAY_STUDY, DELAY_KEY, COMPENSATED
    exact, minus, plus = delay_errors(d)
    uncompensated = d.studies[study][~d.studies[study]["controller.planing_compensation"]]
    parts = []
    for m, claim in (
        ("max_abs_z_error", "oscillations grow"),
        ("max_immersion", "immersion deeper"),
        ("planing_fraction", "planing lasts longer"),
    ):
        at_exact, at_minus, at_plus = d.medians(study, key, (exact, minus, plus), m, compensated)
        shown = share if m == "planing_fraction" else mm
        parts.append(
            Part(
                claim,
                grows(at_exact, at_minus) and grows(at_exact, at_plus),
                f"{quantity(m).label}: {shown(at_exact)} with the exact delay, "
                f"{shown(at_minus)} at {percent(minus)}, {shown(at_plus)} at {percent(plus)}",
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
    low, high = (factor * PAPER_DELAY_ERROR for factor in ABOUT)
    # A loss of tracking is the error's only when the exact delay itself tracks.
    exact_share = d.tracking_share(study, key, d.nominal(study, key), compensated)
    parts = []
    for sign, name in ((1, "positive"), (-1, "negative")):
        search = d.boundaries[f"delay_error_{name}"]
        exact_tracks = exact_share >= search.stable_fraction
        baseline = "" if exact_tracks else (
            f"the exact delay itself tracks on only {exact_share:.0%} of the seeds, below "
            f"{search.stable_fraction:.0%}, so no loss is the error's; ")
        values = [v for v in d.grid(study, key) if sign * v > 0]
        lost = [v for v in values if d.tracking_share(study, key, v, compensated) < search.stable_fraction]
        searched = f"[{search.arg('--from')}, {search.arg('--to')}]"
        found = (
            f"boundary search on {searched}: {search.result['boundary']:+.3f}"
            if search.result
            else f"boundary search on {searched}: no boundary, {search.error.split(key + ': ', 1)[-1]}"
        )
        first_lost = min(lost, key=abs) if lost else None
        parts.append(
            Part(
                f"unstable beyond about {percent(sign * PAPER_DELAY_ERROR)}",
                exact_tracks and first_lost is not None and low <= abs(first_lost) <= high,
                baseline + (f"first loss of tracking at {first_lost:+.0%}" if lost else
                            f"every run tracks up to {max(values, key=abs):+.0%}") + f"; {found}",
            )
        )
    return Finding("4", "The vehicle goes unstable when the delay error exceeds about 20 %.", parts, study=study)


def finding_noise_deflections(d: Data) -> Finding:
    study, key = NOISE_AMPLITUDE
    nominal, noisy = high_noise(d)
    parts = []
    for metric, name in (("max_abs_delta_f", "fin"), ("max_abs_delta_c", "cavitator")):
        base, high = d.medians(study, key, (nominal, noisy), metric)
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
    """Increase of the median max immersion from the nominal to the high wall noise, m."""
    study, key = NOISE_AMPLITUDE
    nominal, noisy = high_noise(d)
    return d.median(study, key, noisy, "max_immersion") - d.median(study, key, nominal, "max_immersion")


def finding_noise_depth(d: Data) -> Finding:
    study, key = NOISE_AMPLITUDE
    base, high = d.medians(study, key, high_noise(d), "max_immersion")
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
    study, key = NOISE_BANDWIDTH
    imm = d.medians(study, key, slow_noise(d), "max_immersion")
    err = d.medians(study, key, slow_noise(d), "max_abs_z_error")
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
    study, key = NOISE_BANDWIDTH
    parts = []
    for metric, name in (("max_abs_delta_f", "fin"), ("max_abs_delta_c", "cavitator")):
        fast, slow = d.medians(study, key, slow_noise(d), metric)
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
    study, key = NOISE_BANDWIDTH
    nominal, fastest = d.nominal(study, key), d.grid(study, key)[-1]
    amplitude_study, amplitude_key = NOISE_AMPLITUDE
    silent = d.nearest(amplitude_study, amplitude_key, d.case("no_noise", amplitude_key))
    quiet = d.median(amplitude_study, amplitude_key, silent, "max_abs_z_error")
    base = d.median(study, key, nominal, "max_abs_z_error")
    fast = d.median(study, key, fastest, "max_abs_z_error")
    sampling = 2 * math.pi / float(d.scenario.get("controller.sample_time", d.scenario["simulation.dt"]))
    excess = (fast - quiet) / (base - quiet)
    return Finding(
        "9",
        "Wall noise faster than the controller's sampling has no effect.",
        [
            Part(
                "no effect",
                excess < NO_EFFECT_BELOW,
                f"at {fastest:.0f} rad/s (sampling at {sampling:.0f} rad/s) the median max |z - z_ref| is {mm(fast)}, "
                f"against {mm(quiet)} without noise and {mm(base)} at {nominal:g} rad/s: {excess:.0%} of the "
                f"{nominal:g} rad/s effect remains (counted as no effect below {NO_EFFECT_BELOW * 100:g} %)",
            )
        ],
        study=study,
    )


def finding_amplitude_depth(d: Data) -> Finding:
    study, key = AMPLITUDE
    amplitudes = list(amplitude_cases(d).values())
    depth = dict(zip(amplitudes, d.medians(study, key, amplitudes, "max_immersion")))
    parts = []
    for lower, upper in zip(amplitudes, amplitudes[1:]):
        evidence = f"{mm(depth[upper])} at {upper:g} m"
        if not parts:
            evidence = f"max immersion {mm(depth[lower])} at {lower:g} m, " + evidence
        parts.append(Part(f"{lower:g} -> {upper:g} m", grows(depth[lower], depth[upper]), evidence))
    return Finding("10", "The maximum planing depth grows with the manoeuvre amplitude (15, 18, 20 m).", parts, study=study)


def finding_amplitude_controls(d: Data) -> Finding:
    study, key = AMPLITUDE
    amplitudes = list(amplitude_cases(d).values())
    smallest, largest = amplitudes[0], amplitudes[-1]
    fin = d.medians(study, key, (smallest, largest), "max_abs_delta_f")
    cav = d.medians(study, key, (smallest, largest), "max_abs_delta_c")
    return Finding(
        "11",
        "Across those amplitudes the fin deflection stays basically the same, while the cavitator deflection "
        "grows a little with the planing.",
        [
            Part("fin about the same", same(*fin), f"max |fin deflection| {fin[0]:.3f} -> {fin[1]:.3f} rad "
                 f"({percent(change(*fin))}) from {smallest:g} to {largest:g} m"),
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
