"""supercav: dynamics and control of a supercavitating vehicle with cavity memory.

The C++ engine at full speed from Python::

    import supercav
    run = supercav.simulate(**{"controller.delay_error": 0.2})
    run.metrics["max_abs_z_error"], run.trajectory["z"]

``simulate`` runs one scenario, ``analyze`` gives the controllability analysis
and the loop as built, ``bode`` its broken-loop frequency responses,
``sweep`` runs a sweep file locally or on a Dask cluster, and ``supercav.plot``
draws the figures. Bad input raises ValueError with the command line's message.
"""

from .api import Result, analyze, bode, resolve_scenario, scenario_keys, simulate
from .sweeps import sweep

__all__ = ["Result", "analyze", "bode", "resolve_scenario", "scenario_keys", "simulate", "sweep"]
