"""Typed results: the metrics dict carries Python types, and supercav.quantities
(the engine's own table) names, labels and units every metric, column and key."""

import supercav


def test_quantities_cover_every_metric_column_and_key_of_a_run():
    run = supercav.simulate(**{"simulation.duration": 0.2})
    by_kind = {}
    for q in supercav.quantities.all_quantities():
        by_kind.setdefault(q.kind, []).append(q.name)
    assert by_kind["metric"] == list(run.metrics)
    assert by_kind["column"] == list(run.trajectory)
    assert by_kind["key"] == supercav.scenario_keys()


def test_metrics_are_typed_and_their_units_come_from_the_engine():
    finished = supercav.simulate(**{"simulation.duration": 0.2}).metrics
    assert finished["diverged"] is False and finished["diverged_at"] is None and finished["stop_reason"] == ""
    assert type(finished["planing_episodes"]) is int
    assert all(type(finished[name]) is float for name in ("simulated_time", "rms_z_error", "max_abs_q"))
    diverged = supercav.simulate(**{"actuator.bandwidth": 20}).metrics
    assert diverged["diverged"] is True and type(diverged["diverged_at"]) is float
    assert isinstance(diverged["stop_reason"], str) and diverged["stop_reason"] != ""
    unit = {name: supercav.quantities.quantity(name).unit for name in finished}
    assert unit["max_abs_z_error"] == "m" and unit["max_abs_q"] == "rad/s" and unit["max_abs_planing_force"] == "N"
    assert unit["diverged_at"] == "s" and unit["planing_fraction"] == "1" and unit["diverged"] == "-"
