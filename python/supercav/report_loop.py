"""The report's section on the loop as built and the planing loop with a delay.

It puts the boundaries `supercav analyze` predicts for the sampled free-flight
loop next to the simulated ones and reads the planing loop's stability chart.
Inputs: ``<report>/boundaries/actuator_bandwidth.json`` (the paper scenario,
20 noise seeds) and ``<report>/loop/actuator_bandwidth_no_noise.json`` (the
noise-free scenario), both written by ``supercav boundary --json``; the
analysis and the sample-time runs come from the engine through the bindings.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from supercav import api
from supercav import plot as run_plots
from supercav.report_data import poles_text

# Controller sample times run for the simulated side (multiples of dt = 1e-4 s).
SAMPLE_TIMES = [round(0.0005 + 0.0001 * i, 4) for i in range(8)]
# Actuator bandwidths around the boundaries, run noise-free (rad/s).
BANDWIDTHS = [135.0, 137.5, 140.0, 142.5, 145.0, 147.5, 150.0, 152.5, 155.0]
# Cavitator actuator bandwidths around its upper boundary, the fin as configured, run noise-free (rad/s).
CAVITATOR_BANDWIDTHS = [200.0, 205.0, 210.0, 215.0, 220.0, 230.0, 250.0, 300.0]
# Duration of the run that shows a growth too slow for the 4 s manoeuvre (s).
LONG_RUN = 12.0


@dataclass
class LoopReport:
    analysis: dict
    bode: dict
    boundary_noise: dict | None
    boundary_no_noise: dict | None
    sample_time_runs: dict[float, dict]
    bandwidth_runs: dict[float, dict]
    cavitator_runs: dict[float, dict]
    radius: float
    no_noise_scenario: Path

    @classmethod
    def load(cls, root: Path, scenarios: Path) -> LoopReport:
        def boundary(path: Path) -> dict | None:
            return json.loads(path.read_text()) if path.is_file() and path.stat().st_size else None

        no_noise = scenarios / "no_noise.toml"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", api.RunWarning)  # boundary runs leave the envelope; the report says so
            runs = {T: api.simulate(no_noise, **{"controller.sample_time": T}).metrics for T in SAMPLE_TIMES}
            bandwidth_runs = {w: api.simulate(no_noise, **{"actuator.bandwidth": w}).metrics for w in BANDWIDTHS}
            cavitator_runs = {w: api.simulate(no_noise, **{"actuator.cavitator.bandwidth": w}).metrics
                              for w in CAVITATOR_BANDWIDTHS}
        analysis = api.analyze()
        return cls(
            analysis=analysis,
            bode=api.bode(),
            boundary_noise=boundary(root / "boundaries" / "actuator_bandwidth.json"),
            boundary_no_noise=boundary(root / "loop" / "actuator_bandwidth_no_noise.json"),
            sample_time_runs=runs,
            bandwidth_runs=bandwidth_runs,
            cavitator_runs=cavitator_runs,
            radius=api.resolve_scenario()["vehicle"]["R"],
            no_noise_scenario=no_noise,
        )

    def figures(self) -> dict[str, plt.Figure]:
        return {"loop_bode": run_plots.bode(self.bode), "planing_chart": self.chart_figure()}

    def chart(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        points = self.analysis["planing_loop"]["chart"]
        errors = np.array(sorted({p["delay_error"] for p in points}))
        bandwidths = np.array(sorted({p["bandwidth"] for p in points}))
        grid = np.full((errors.size, bandwidths.size), np.nan)
        for p in points:
            grid[np.argmin(abs(errors - p["delay_error"])), np.argmin(abs(bandwidths - p["bandwidth"]))] = p[
                "spectral_abscissa"
            ]
        return errors, bandwidths, grid

    def chart_figure(self) -> plt.Figure:
        errors, bandwidths, grid = self.chart()
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for j, w in enumerate(bandwidths):
            ax.plot(100 * errors, grid[:, j], marker="o", markersize=3, label=f"{w:g} rad/s")
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.set_xlabel("delay error (%)")
        ax.set_ylabel("spectral abscissa (1/s)")
        ax.set_title("Planing loop frozen at the deepest contact: rightmost root against delay error")
        ax.legend(title="actuators", fontsize=8, ncol=2)
        fig.tight_layout()
        return fig


def _boundary(loop: dict, parameter: str, side: str) -> float:
    """The stable end of the nearest change of stability on `side` ("down" or "up")."""
    return loop["boundaries"][parameter][side]["value"]


def _number(value: float | None, spec: str, unit: str = "") -> str:
    """`value` formatted with `spec`, or 'none' (a missing or infinite bound)."""
    if value is None:
        return "none"
    return "inf" if np.isinf(value) else f"{value:{spec}}{unit}"


def _simulated_sample_time(r: LoopReport, tracking_limit: float) -> tuple[str, str, str, float | None]:
    """Longest sample that tracks, longest whose immersion stays below R (text and s), first diverging."""
    times = sorted(r.sample_time_runs)

    def longest(condition) -> float | None:
        good = [T for T in times if condition(r.sample_time_runs[T])]
        return max(good) if good else None

    def last(condition) -> str:
        seconds = longest(condition)
        return _number(None if seconds is None else 1e3 * seconds, ".1f", " ms")

    tracks = last(lambda m: not m["diverged"] and m["max_abs_z_error"] < tracking_limit)
    inside = last(lambda m: not m["diverged"] and m["max_immersion"] < r.radius)
    inside_s = longest(lambda m: not m["diverged"] and m["max_immersion"] < r.radius)
    diverged = [T for T in times if r.sample_time_runs[T]["diverged"]]
    return tracks, inside, f"{1e3 * min(diverged):.1f} ms" if diverged else "none", inside_s


def _simulated_fastest_cavitator(r: LoopReport, tracking_limit: float) -> tuple[str, str, float | None]:
    """Fastest cavitator bandwidth that tracks below the first that does not (text and rad/s), and that first one."""
    tracked = {w: not m["diverged"] and m["max_abs_z_error"] < tracking_limit for w, m in r.cavitator_runs.items()}
    lost = [w for w in sorted(tracked) if not tracked[w]]
    below = [w for w in sorted(tracked) if tracked[w] and (not lost or w < lost[0])]
    fastest = max(below) if below else None
    return (_number(fastest, "g", " rad/s"), f"{lost[0]:g} rad/s" if lost else "none", fastest)


def _margins_table(loop: dict) -> str:
    rows = ["| input broken | gain margin | phase margin | delay margin | disk margin (alpha; gain range) |", "|---|---|---|---|---|"]
    for name, m in loop["margins"].items():
        upper = m["gain_margin"]["upper"]
        disk = m["disk"]
        rows.append(
            f"| {name} | {_number(m['gain_margin']['lower'], '.3g')} to {'inf' if upper is None else _number(upper, '.3g')} "
            f"| {_number(m['phase_margin_deg'], '.2f', ' deg')} | {_number(1e6 * m['delay_margin_s'], '.0f', ' us')} "
            f"| {_number(disk['alpha'], '.3g')}; {_number(disk['gain'][0], '.3f')} to {_number(disk['gain'][1], '.3f')} |"
        )
    d = loop["disk_margin"]
    rows.append(
        f"| both at once | | +-{_number(d['phase_deg'], '.2f', ' deg')} | "
        f"| {_number(d['alpha'], '.3g')}; {_number(d['gain'][0], '.3f')} to {_number(d['gain'][1], '.3f')} |"
    )
    return "\n".join(rows)


def section(r: LoopReport, tracking_limit: float, figure, number: int) -> str:
    """Markdown for the section; ``figure(stem, caption)`` embeds a figure."""
    loop, planing = r.analysis["loop"], r.analysis["planing_loop"]
    predicted_bandwidth = _boundary(loop, "bandwidth", "down")
    predicted_sample = _boundary(loop, "sample_time", "up")
    s_plane = loop["s_plane_eigenvalues"]
    slow = s_plane[np.argmax(s_plane.real)]
    continuous = loop["continuous_eigenvalues"]
    slow_continuous = continuous[np.argmax(continuous.real)]

    rows = ["| quantity | predicted (sampled free-flight loop) | simulated | difference |", "|---|---|---|---|"]
    for label, b in (("slowest actuator, noise-free run", r.boundary_no_noise),
                     ("slowest actuator, paper noise (20 seeds, 90 % track)", r.boundary_noise)):
        if b is None:
            rows.append(f"| {label} | {predicted_bandwidth:.1f} rad/s | no boundary found | |")
        else:
            rows.append(
                f"| {label} | {predicted_bandwidth:.1f} rad/s | {b['boundary']:.1f} rad/s "
                f"| {100 * (b['boundary'] / predicted_bandwidth - 1):+.1f} % |"
            )
    tracks, inside, diverges, inside_s = _simulated_sample_time(r, tracking_limit)
    sample_difference = f"{100 * (inside_s / predicted_sample - 1):+.1f} % (below R)" if inside_s else ""
    rows.append(
        f"| longest controller sample, noise-free | {1e3 * predicted_sample:.3f} ms | tracks up to {tracks}; "
        f"immersion below R up to {inside}; diverges from {diverges} | {sample_difference} |"
    )
    predicted_cavitator = _boundary(loop, "cavitator_bandwidth", "up")
    fastest, first_lost, fastest_value = _simulated_fastest_cavitator(r, tracking_limit)
    cavitator_difference = (
        f"{100 * (fastest_value / predicted_cavitator - 1):+.1f} % (last tracking run)"
        if fastest_value is not None and predicted_cavitator is not None else ""
    )
    rows.append(
        f"| fastest cavitator actuator, fin at {loop['bandwidths']['fin']:g} rad/s, noise-free "
        f"| {_number(predicted_cavitator, '.1f', ' rad/s')} | tracks up to {fastest}; loses the track from "
        f"{first_lost} | {cavitator_difference} |"
    )
    table = "\n".join(rows)

    at = r.analysis
    slow_sim = r.boundary_no_noise["boundary"] if r.boundary_no_noise else None
    slow_sim_analysis = (
        api.analyze(r.no_noise_scenario, **{"actuator.bandwidth": slow_sim}) if slow_sim is not None else None
    )
    growth = ""
    if slow_sim_analysis is not None:
        g = slow_sim_analysis["loop"]["s_plane_eigenvalues"].real.max()
        planing_there = slow_sim_analysis["planing_loop"]
        growth = (
            f" At the simulated noise-free boundary ({slow_sim:.1f} rad/s) the free-flight loop grows at "
            f"{g:.2f} 1/s, a factor {np.exp(4 * g):.3g} over the 4 s run if nothing else acted; "
            + (
                f"the frozen planing loop there has the spectral abscissa {planing_there['spectral_abscissa']:.2f} 1/s."
                if planing_there is not None
                else f"that run is not a valid one at its end ({slow_sim_analysis['undefined']['planing_loop']}): "
                "the oscillation has grown in pitch while |z - z_ref| stayed below the limit, so the 5 cm rule "
                "puts the simulated boundary below the valid one."
            )
        )

    sample_growth = ""
    if inside_s is not None and inside_s > predicted_sample:
        # Slow growth hides within 4 s: the same sample over a longer run.
        g = api.analyze(r.no_noise_scenario, **{"controller.sample_time": inside_s})["loop"]["s_plane_eigenvalues"]
        g = g.real.max()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", api.RunWarning)
            longer = api.simulate(r.no_noise_scenario,
                                  **{"controller.sample_time": inside_s, "simulation.duration": LONG_RUN}).metrics
        events = []
        if not longer["valid"]:
            events.append(f"leaves the validity envelope at t = {longer['invalid_at']:.2f} s "
                          f"({longer['invalid_reason']})")
        if longer["diverged"]:
            events.append(f"diverges at t = {longer['diverged_at']:.2f} s")
        fate = " and ".join(events) or "still tracks inside the validity envelope"
        sample_growth = (f" There the sampled loop grows at {g:.2f} 1/s, a factor {np.exp(4 * g):.3g} over the 4 s "
                         f"run, too slow to show within it: a {LONG_RUN:g} s run at {inside} {fate}.")

    valid = [w for w in BANDWIDTHS if not r.bandwidth_runs[w]["diverged"]
             and r.bandwidth_runs[w]["max_immersion"] < r.radius
             and r.bandwidth_runs[w]["max_abs_z_error"] < tracking_limit]
    lowest_valid = min(valid) if valid else None
    below = [w for w in BANDWIDTHS if lowest_valid is not None and w < lowest_valid]
    valid_text = (
        f"Down to {lowest_valid:g} rad/s they track with the immersion of the paper run "
        f"({1e3 * r.bandwidth_runs[lowest_valid]['max_immersion']:.1f} mm at most, below R)"
        + (f"; at {max(below):g} rad/s the immersion reaches {r.bandwidth_runs[max(below)]['max_immersion']:.3g} m."
           if below else ".")
        if lowest_valid is not None
        else "None of them stays below R."
    )

    errors, bandwidths, grid = r.chart()
    configured = loop["bandwidths"]["fin"]
    column = int(np.argmin(abs(bandwidths - configured)))
    at_configured = grid[:, column]
    worst = int(np.argmax(at_configured))
    unstable_cells = [(e, w) for i, e in enumerate(errors) for j, w in enumerate(bandwidths) if grid[i, j] > 0.0]
    slowest_always_stable = min(
        (w for j, w in enumerate(bandwidths) if np.all(grid[:, j] < 0.0)), default=None
    )
    contact = planing["contact"]
    gradient = planing["gradient"]
    between_text = (
        f"Between {lowest_valid:g} and {predicted_bandwidth:.1f} rad/s the free-flight loop is unstable, but "
        "slowly, and the planing episodes, whose frozen loop is better damped at these bandwidths (chart below), "
        "take the growth out again. Further down the oscillation grows through the run."
        if lowest_valid is not None and lowest_valid < predicted_bandwidth
        else ""
    )
    loop_verdict = "The loop is stable:" if loop["stable"] else "The loop is unstable:"
    tracking_poles = poles_text({})  # the analysed scenario is the paper's
    contact_text = (
        f"the deepest contact of the paper run (h0 = {1e3 * contact['immersion']:.2f} mm, "
        f"alpha0 = {contact['angle']:.4f} rad at t = {contact['time']:.3f} s)"
        if contact.get("time") is not None
        else f"the contact the scenario sets (h0 = {1e3 * contact['immersion']:.2f} mm, alpha0 = {contact['angle']:.4f} rad)"
    )
    stable_everywhere = bool(np.all(at_configured < 0.0))
    span = f"from {100 * errors[0]:+.0f} % to {100 * errors[-1]:+.0f} %"
    abscissa = (f"the spectral abscissa ranges from {at_configured.min():.1f} to {at_configured.max():.1f} 1/s, "
                f"the least stable at {100 * errors[worst]:+.0f} %")
    if stable_everywhere:
        delay_verdict = (
            f"With the configured {configured:g} rad/s actuators the planing loop stays stable for every delay "
            f"error {span}: {abscissa}. So a wrong delay cannot destabilise this model's planing loop at these "
            "actuators, which is why no delay-error boundary shows up in the simulation (finding 4)."
        )
    else:
        lost = [e for e, a in zip(errors, at_configured) if a >= 0.0]
        delay_verdict = (
            f"With the configured {configured:g} rad/s actuators the planing loop is unstable for delay errors "
            f"{', '.join(f'{100 * e:+.0f} %' for e in lost)} of those {span}: {abscissa}."
        )
    if unstable_cells:
        slowest = "none" if slowest_always_stable is None else f"{slowest_always_stable:g} rad/s"
        delay_verdict += (
            f" Over the chart {len(unstable_cells)} of the {grid.size} points are unstable, all at "
            f"{min(w for _, w in unstable_cells):g} to {max(w for _, w in unstable_cells):g} rad/s; the slowest "
            f"actuator stable over the whole range of delay errors is {slowest}."
        )
    else:
        delay_verdict += f" Every one of the {grid.size} chart points is stable."
    return f"""## {number}. The loop as built, and planing with a delay

`supercav analyze` models the loop the simulation runs: the paper's law, linear
in free flight, sampled every {1e3 * loop['sample_time']:g} ms with a zero-order hold, around the
vehicle and its first-order actuators ({configured:g} rad/s); docs/analysis.md
gives the method. {loop_verdict} its slowest pair sits at
{slow.real:.1f} {'+' if slow.imag >= 0 else '-'} {abs(slow.imag):.0f}i 1/s ({slow_continuous.real:.1f} without the hold), where the
law alone would place the poles at {tracking_poles}: the difference is the
actuator lag and the hold, which the law ignores.

{_margins_table(loop)}

The fin's loop tolerates less than {1e6 * loop['margins']['fin']['delay_margin_s']:.0f} us of extra delay and a
{100 * (1 - loop['margins']['fin']['gain_margin']['lower']):.0f} % loss of fin effectiveness; the law's cancellation is a
difference of large terms across both channels, and a mismatch between them
costs more than a slower sample on both (the sample-time boundary below).

{figure("loop_bode", "Frequency responses of the loop broken at the fin and at the cavitator command, the other input closed (supercav analyze --bode).")}

### Predicted and simulated boundaries

{table}

The prediction is a linear free-flight boundary; a run is judged by whether it
keeps |z - z_ref| below {100 * tracking_limit:g} cm for 4 s, while its afterbody planes
{100 * r.bandwidth_runs[max(BANDWIDTHS)]['planing_fraction']:.0f} % of the time. Noise-free runs at fixed bandwidths show two regimes below
the prediction. {valid_text} {between_text}{growth}
On the 0.1 ms grid the simulation allows (a sample must be a multiple of dt),
the last 4 s run whose immersion stays below R is at {inside}, the first multiple
above the predicted {1e3 * predicted_sample:.3f} ms.{sample_growth} Beyond it the
runs plane deeper than the body radius before they diverge, which the 5 cm rule
alone does not see.

### Planing with a delay

Linearised about {contact_text}, the planing force responds to the
transom offset and the cavity-axis angle with dF_p = {gradient['c_e']:.0f} de {gradient['c_alpha']:+.0f} dalpha_g
(m/s^2 per m and per rad). With the plant's delay tau = {1e3 * planing['tau']:.0f} ms and the controller's
tau_hat = tau (1 + delay error), the loop has two delays; its rightmost roots (spectral
discretisation and Newton, docs/analysis.md) at the configured delay error are
{planing['roots'][0].real:.2f} {'+-' if abs(planing['roots'][0].imag) > 0 else ''} {abs(planing['roots'][0].imag):.0f}i 1/s.

{figure("planing_chart", "Spectral abscissa of the frozen planing loop against the delay error, one line per actuator bandwidth (both channels).")}

{delay_verdict} The reason is the size of the
planing stiffness against the loop's own: the residual the wrong delay leaves,
P dF_p(x(t - tau) - x(t - tau_hat)), is at most about {abs(gradient['c_alpha']):.0f} m/s^2 per rad of
angle, against outer-loop gains of {at['outer_loop_gain'][0][0] * -1:.0f} 1/s^2 and
{at['outer_loop_gain'][1][2] * -1:.0f} 1/s^2; it shifts the lightly damped pair the actuator lag
leaves, and only where that pair is already close to the axis does it push it
across. The frozen analysis is conservative in one respect and optimistic in
another: planing is intermittent, so a slightly unstable planing loop need not
diverge, while the switching between modes is not analysed.
"""
