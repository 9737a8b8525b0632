"""Controllers written in Python: supercav.simulate(scenario, controller=fn)."""

import math
import warnings

import numpy as np
import pytest

import supercav
from test_independent_model import DEFAULTS, planing, reference, vehicle

SHORT = {"simulation.duration": 1.5, "cavity.noise.amplitude": 0.0}


def paper_controller(delay_error=0.0):
    """The paper's feedback-linearising law (MODEL.md section 5) as fn(t, x, history),
    from the independent Python model's vehicle, planing formula and reference."""
    p = dict(DEFAULTS)
    p["maneuver.pitch_alignment"] = 0.9  # the paper scenario's
    veh = vehicle(p)
    V, L, R = p["vehicle.V"], p["vehicle.L"], p["vehicle.R"]
    a, b, gv, pv = (np.array(veh[k]) for k in ("a", "b", "gv", "pv"))
    b_inv = np.linalg.inv(b)
    tau_hat = veh["tau"] * (1.0 + delay_error)
    Ts = p["simulation.dt"]
    k110, k111, k220, k221 = 40000.0, 400.0, 90000.0, 600.0

    def remembered(t, x, history):
        """Linear interpolation of the samples (and this one) at t; the past before 0 is at rest."""
        if t <= 0.0:
            return np.zeros(3)
        samples = np.vstack([history[:, 1:4], x[:3]])
        position = t / Ts
        j = min(int(position), len(samples) - 2)
        s = min(position - j, 1.0)
        return (1.0 - s) * samples[j] + s * samples[j + 1]

    def fn(t, x, history):
        z, th, w, q = x[:4]
        zd, thd, wd = remembered(t - tau_hat, x, history)
        _, _, force = planing(z + L * th - zd, th - thd + wd / V, veh["gap0"], V, L, R)
        zr, zr1, zr2, zr3 = reference(t, p)
        th_r, q_r, qd_r = -0.9 * zr1 / V, -0.9 * zr2 / V, -0.9 * zr3 / V
        v1 = -k110 * (z - zr) - k111 * (w - V * th - zr1)
        v2 = -k220 * (th - th_r) - k221 * (q - q_r)
        demand = np.array([zr2 + v1 - a[0, 0] * w - (a[0, 1] - V) * q - gv[0] - pv[0] * force,
                           qd_r + v2 - a[1, 0] * w - a[1, 1] * q - gv[1] - pv[1] * force])
        return b_inv @ demand

    return fn


def test_the_papers_controller_written_in_python_matches_the_engines():
    engine = supercav.simulate(**SHORT)
    python = supercav.simulate(controller=paper_controller(), **SHORT)
    assert engine.metrics["planing_fraction"] > 0.05  # the planing estimate is exercised
    for column in ("z", "theta", "w", "q", "delta_f", "delta_c", "delta_f_cmd", "delta_c_cmd", "immersion"):
        np.testing.assert_allclose(python.trajectory[column], engine.trajectory[column], rtol=0, atol=1e-9,
                                   err_msg=column)
    assert python.metrics["planing_episodes"] == engine.metrics["planing_episodes"]


def test_the_function_sees_measurements_actuators_and_its_own_history():
    seen = []

    def hold(t, x, history):
        seen.append((t, np.array(x), history.copy()))
        return (0.1, 0.03)

    run = supercav.simulate(controller=hold, **{"simulation.duration": 0.01, "controller.sample_time": 0.001})
    assert [round(t, 9) for t, _, _ in seen] == [round(0.001 * k, 9) for k in range(11)]
    t5, x5, history5 = seen[5]
    assert history5.shape == (5, 7)
    np.testing.assert_array_equal(history5[:, 0], [t for t, _, _ in seen[:5]])
    np.testing.assert_array_equal(history5[4, 1:], seen[4][1])
    assert x5.shape == (6,)
    assert 0.03 < x5[5] < 0.0322  # the cavitator lags from its trim 0.0321 to the held 0.03
    assert run.trajectory["delta_f_cmd"][-1] == 0.1
    assert run.controller == "python: test_the_function_sees_measurements_actuators_and_its_own_history.<locals>.hold"
    assert run.scenario_toml.startswith("# The Python function test_the_function_sees_measurements_actuators_and_its"
                                        "_own_history.<locals>.hold flew this run, not the [controller] below")
    assert supercav.simulate(**{"simulation.duration": 0.01}).controller == "feedback_linearizing"


def test_settings_of_a_controller_type_warn_only_when_that_type_could_fly():
    horizon = {"simulation.duration": 0.005, "controller.receding_horizon.horizon": 0.2}
    with pytest.warns(UserWarning, match=r'controller\.receding_horizon\.horizon: has no effect'):
        supercav.simulate(**horizon)
    # What a Python function reads is its own: no claim about the keys it ignores.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        supercav.simulate(controller=lambda t, x, history: (0.0, 0.03), **horizon)


def test_history_is_read_only():
    def poke(t, x, history):
        if len(history):
            history[0, 0] = 1.0
        return (0.0, 0.0)

    with pytest.raises(ValueError, match="read-only"):
        supercav.simulate(controller=poke, **{"simulation.duration": 0.001})


def test_errors_inside_the_function_surface_and_stop_the_run():
    calls = []

    def failing(t, x, history):
        calls.append(t)
        if len(calls) == 3:
            raise ZeroDivisionError("gain schedule undefined")
        return (0.1, 0.03)

    with pytest.raises(ZeroDivisionError, match="gain schedule undefined"):
        supercav.simulate(controller=failing, **SHORT)
    assert len(calls) == 3
    for wrong in ("up", (True, False), np.array([[0.1], [0.03]]), (0.1, 0.03, 0.0), None, (1j, 0.0)):
        with pytest.raises(TypeError, match=r"^controller: expected two deflections \[delta_f, delta_c\] \(rad\), got "):
            supercav.simulate(controller=lambda t, x, h: wrong, **SHORT)
    # Integers are numbers of radians, and numpy's floats as good as Python's.
    for right in ((0, 0), np.array([0.1, 0.03], dtype=np.float32), [np.float64(0.1), 0.03]):
        supercav.simulate(controller=lambda t, x, h: right, **SHORT)
    with pytest.raises(ValueError, match=r"controller: returned a non-finite deflection \[nan, 0\.03\] at t = 0\.01"):
        supercav.simulate(controller=lambda t, x, h: (float("nan") if t >= 0.01 else 0.1, 0.03), **SHORT)


def test_the_plant_applies_the_scenarios_limits_to_a_python_controller():
    run = supercav.simulate(controller=lambda t, x, h: (1.0, -1.0),
                            **SHORT, **{"actuator.max_deflection": 0.2, "actuator.max_rate": 5.0})
    assert run.metrics["max_abs_delta_f"] <= 0.2
    assert run.metrics["max_abs_delta_f_rate"] <= 5.0
    assert run.metrics["clamped_fraction"] > 0.0
    assert not math.isnan(run.trajectory["z"][0])
