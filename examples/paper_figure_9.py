"""The paper's Fig. 9: the manoeuvre flown at 15, 18 and 20 m, overlaid.

    PYTHONPATH=build/python /usr/bin/python3 examples/paper_figure_9.py [OUT_FOLDER]

Writes fig9_amplitudes.png (height and reference, immersion, fin and cavitator
deflections) and prints how the deepest immersion grows with the amplitude.
"""

import sys
from pathlib import Path

import supercav
from supercav import plot

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")
out.mkdir(parents=True, exist_ok=True)
# Each run named for its amplitude, so that a warning says which one it is about.
runs = {f"{a:g} m": supercav.simulate({"name": f"amplitude_{a:g}", "maneuver": {"amplitude": a}})
        for a in (15.0, 18.0, 20.0)}
figure = plot.trajectory_overlay({label: run.to_dataframe() for label, run in runs.items()},
                                 title="Obstacle avoidance at 15, 18 and 20 m")
figure.savefig(out / "fig9_amplitudes.png", dpi=120)
for label, run in runs.items():
    print(f"{label}: max immersion {1000 * run.metrics['max_immersion']:.1f} mm, "
          f"max |delta_f| {run.metrics['max_abs_delta_f']:.3f} rad, max |delta_c| {run.metrics['max_abs_delta_c']:.3f} rad")
print(f"-> {out / 'fig9_amplitudes.png'}")
