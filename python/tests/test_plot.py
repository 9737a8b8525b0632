"""Figures render to PNG without a display."""

import matplotlib

import supercav
from supercav import plot

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_backend_needs_no_display():
    assert matplotlib.get_backend().lower() == "agg"


def test_run_figures_render_from_a_result_and_from_a_csv(tmp_path):
    run = supercav.simulate(**{"simulation.duration": 1.5})
    for make in (plot.trajectory_figure, plot.controls_figure):
        fig = make(run)
        path = tmp_path / f"{make.__name__}.png"
        fig.savefig(path)
        assert path.read_bytes()[:8] == PNG_SIGNATURE
        assert path.stat().st_size > 10_000
    # The CLI's figure step reads trajectory.csv and uses the same functions.
    csv = tmp_path / "trajectory.csv"
    csv.write_text(",".join(run.trajectory) + "\n" + "\n".join(
        ",".join(repr(float(run.trajectory[c][i])) for c in run.trajectory) for i in range(len(run.trajectory["t"]))))
    assert plot.main([str(tmp_path)]) == 0
    assert (tmp_path / "trajectory.png").read_bytes()[:8] == PNG_SIGNATURE


def test_planing_episodes_are_shaded():
    run = supercav.simulate(**{"cavity.noise.amplitude": 0.0})
    fig = plot.trajectory_figure(run)
    depth_axes = fig.axes[0]
    labels = {patch.get_label() for patch in depth_axes.patches}
    assert {"bottom planing", "top planing"} <= labels
