"""The paper's Figs. 5 and 6: the 17.5 m obstacle-avoidance run with +-10 % wall noise.

    PYTHONPATH=build/python /usr/bin/python3 examples/paper_figures_5_6.py [OUT_FOLDER]

Writes fig5_trajectory.png (height against the reference, planing shaded,
immersion) and fig6_controls.png (fin and cavitator deflections, pitch rate).
"""

import sys
from pathlib import Path

import supercav
from supercav import plot

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")
out.mkdir(parents=True, exist_ok=True)
run = supercav.simulate()  # the paper scenario
plot.trajectory_figure(run).savefig(out / "fig5_trajectory.png", dpi=120)
plot.controls_figure(run).savefig(out / "fig6_controls.png", dpi=120)
m = run.metrics
print(f"max |z - z_ref| = {1000 * m['max_abs_z_error']:.2f} mm, max immersion = {1000 * m['max_immersion']:.1f} mm, "
      f"planing {100 * m['planing_fraction']:.1f} % of the time -> {out}")
