"""supercav.reference: the manoeuvre a run tracks, for one's own tracking law."""

import numpy as np
import pytest

import supercav
from test_independent_model import DEFAULTS, reference as independent_reference

MANOEUVRE = {"maneuver.amplitude": 8.0, "maneuver.rise": 1.4, "maneuver.hold": 0.3,
             "maneuver.pitch_alignment": 0.8, "simulation.duration": 3.0, "cavity.noise.amplitude": 0.0}


def test_it_is_the_reference_the_run_records_bit_for_bit():
    run = supercav.simulate(**MANOEUVRE)
    r = supercav.reference(run.trajectory["t"], **MANOEUVRE)
    np.testing.assert_array_equal(r["z"], run.trajectory["z_ref"])
    np.testing.assert_array_equal(r["theta"], run.trajectory["theta_ref"])
    assert np.ptp(r["z"]) == pytest.approx(8.0)  # the overrides were applied


def test_it_agrees_with_the_independent_model_and_pitch_follows_the_climb_rate():
    p = dict(DEFAULTS)
    p.update({k: v for k, v in MANOEUVRE.items() if k.startswith("maneuver.")})
    V = supercav.resolve_scenario(**MANOEUVRE)["vehicle"]["V"]
    times = np.linspace(-0.1, 3.0, 311)
    r = supercav.reference(times, **MANOEUVRE)
    expected = np.array([independent_reference(t, p) for t in times])
    for column, name in enumerate(("z", "z_dot", "z_ddot", "z_dddot")):
        np.testing.assert_allclose(r[name], expected[:, column], rtol=1e-12, atol=1e-9, err_msg=name)
    for pitch, climb in (("theta", "z_dot"), ("q", "z_ddot"), ("q_dot", "z_dddot")):
        np.testing.assert_allclose(r[pitch], -0.8 * r[climb] / V, rtol=1e-15, atol=0.0, err_msg=pitch)


def test_a_number_gives_numbers_and_an_array_gives_arrays():
    one = supercav.reference(1.0)
    assert set(one) == {"z", "z_dot", "z_ddot", "z_dddot", "theta", "q", "q_dot"}
    assert all(isinstance(v, float) for v in one.values())
    many = supercav.reference([0.5, 1.0])
    assert all(isinstance(v, np.ndarray) and v.shape == (2,) for v in many.values())
    assert many["z"][1] == one["z"]


@pytest.mark.parametrize("t", [float("nan"), float("inf"), "1.0", [[0.0, 1.0]], 1j, ["a"], True, None])
def test_a_time_that_is_no_time_is_refused(t):
    with pytest.raises(ValueError, match="supercav.reference: t must be a finite time"):
        supercav.reference(t)


def test_a_misspelt_key_is_refused_as_everywhere():
    with pytest.raises(ValueError, match="maneuver.amplitud: unknown key; did you mean maneuver.amplitude"):
        supercav.reference(1.0, **{"maneuver.amplitud": 12.0})
