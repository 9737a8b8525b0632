"""supercav: dynamics and control of a supercavitating vehicle with cavity memory.

The C++ engine at full speed from Python::

    import supercav
    run = supercav.simulate(**{"controller.delay_error": 0.2})
    run.metrics["max_abs_z_error"], run.trajectory["z"]

``simulate`` runs one scenario, ``analyze`` gives the controllability analysis
and the loop as built, ``bode`` its broken-loop frequency responses,
``sweep`` runs a sweep file locally or on a Dask cluster, ``tracks`` and
``tracking_poles`` give the engine's tracking rule and poles, ``reference`` the
manoeuvre a run tracks (for one's own tracking law), and ``supercav.plot``
draws the figures; ``quantities`` has the label, symbol and unit of every key,
metric and trajectory column from the engine. Bad input raises
``supercav.InputError``, a ValueError, with the command line's message, naming
the argument (an argument of the wrong Python type raises TypeError).
"""

from . import quantities
from ._supercav import InputError
from .api import (Result, RunWarning, analyze, bode, reference, resolve_scenario, scenario_keys, simulate,
                  tracking_poles, tracks)
from .sweeps import sweep

__all__ = ["InputError", "Result", "RunWarning", "analyze", "bode", "quantities", "reference", "resolve_scenario", "scenario_keys",
           "simulate", "sweep", "tracking_poles", "tracks"]
