"""Sweeps and Monte Carlo studies from Python, locally or on a Dask cluster.

Both paths call the same C++ batch function on slices of the run indices; a
run's result depends only on the sweep file and its index, so the rows are the
same however the runs are split.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from numbers import Integral
from pathlib import Path

import numpy as np
import pandas as pd

from . import _supercav
from .api import _overrides, _warn, toml_literal, toml_string


def sweep_document(spec: Mapping) -> str:
    """A sweep given as a dict, as the TOML text of a sweep file.

    Top-level scalars (``base``) come first; each nested mapping (``set``,
    ``grid``, ``monte_carlo``) becomes a table whose keys are written quoted,
    so dotted scenario keys stay whole. ``None`` leaves a key out, as in a
    scenario dict (the base's value stands).
    """
    top = [f"{toml_string(str(key))} = {toml_literal(value)}" for key, value in spec.items()
           if value is not None and not isinstance(value, Mapping)]
    tables = [
        f"\n[{toml_string(str(name))}]\n" + "\n".join(f"{toml_string(str(k))} = {toml_literal(v)}" for k, v in table.items()
                                     if v is not None)
        for name, table in spec.items()
        if isinstance(table, Mapping)
    ]
    return "\n".join(top + tables) + "\n"


def _read_spec(spec) -> tuple[str, str, str]:
    """(TOML text, source name, folder that resolves a relative base)."""
    if isinstance(spec, Mapping):
        return sweep_document(spec), "supercav.sweep spec dict", os.getcwd()
    if not isinstance(spec, (str, os.PathLike)):
        raise TypeError(f"supercav.sweep: spec must be a sweep file's path or a dict, not {type(spec).__name__}")
    return _supercav.read_input_file(str(spec)), str(spec), str(Path(spec).parent)


def run_chunk(text: str, source: str, base_dir: str, sets: list, first: int, count: int, threads: int = 1) -> list:
    """Rows of runs [first, first + count); what each Dask worker executes."""
    return _supercav.run_batch(text, source, base_dir, sets, first, count, threads)[1]


def _is_whole(value) -> bool:
    """An integer, but not a bool: True would pass as 1 because bool is an Integral."""
    return isinstance(value, Integral) and not isinstance(value, bool)


def _progress_bar(total: int, progress: bool | None):
    """A tqdm bar (a widget in a notebook); None shows it only on a terminal."""
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="run", desc="sweep", disable=None if progress is None else not progress)


def sweep(spec, client=None, *, jobs: int | None = None, chunk_size: int | None = None, progress: bool | None = None,
          **overrides) -> pd.DataFrame:
    """Runs a sweep and returns its results, one row per run.

    `spec` is a sweep file's path or the same content as a dict. `overrides`
    (dotted ``--set`` keys) take precedence over the file's ``[set]``. Without
    `client` the runs share `jobs` threads here (0 or None: all cores); with a
    ``dask.distributed.Client`` they go to its workers in chunks of
    `chunk_size` runs, on the workers' threads (`jobs` with a `client`
    raises InputError). The columns are those of ``supercav sweep``'s
    results.csv: run, seed, the swept and sampled keys, then every metric.
    `progress` shows a tqdm bar: True always, False never, None (the default)
    on a terminal or in a notebook; anything else raises TypeError.
    """
    if client is not None and not hasattr(client, "scheduler_info"):
        raise TypeError(f"supercav.sweep: client must be a dask.distributed.Client, not {type(client).__name__} "
                        "(the number of threads is jobs=)")
    if jobs is not None and (not _is_whole(jobs) or jobs < 0):
        raise _supercav.InputError(f"supercav.sweep: jobs must be a whole number of threads, 0 for all cores, not {jobs!r}")
    if client is not None and jobs is not None:
        raise _supercav.InputError(f"supercav.sweep: jobs={jobs!r} and client= cannot both be given: jobs is the number of "
                                   "threads of a local sweep, while the client's runs use its workers' threads")
    if chunk_size is not None and (not _is_whole(chunk_size) or chunk_size < 1):
        raise _supercav.InputError(f"supercav.sweep: chunk_size must be a whole number of runs, at least 1, not {chunk_size!r}")
    # Any string is truthy: progress="no" would show the bar.
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise TypeError(f"supercav.sweep: progress must be True, False or None (on a terminal or in a notebook), "
                        f"not {progress!r}")
    text, source, base_dir = _read_spec(spec)
    sets = _overrides(overrides, "sweep")
    columns, total, plan_warnings = _supercav.sweep_plan(text, source, base_dir, sets)
    _warn(plan_warnings)
    if client is None:
        threads = jobs or os.cpu_count() or 1
        size = chunk_size or max(16 * threads, -(-total // 100))
        calls = [(first, min(size, total - first), threads) for first in range(0, total, size)]
        rows = []
        with _progress_bar(total, progress) as bar:
            for first, count, threads in calls:
                rows += _supercav.run_batch(text, source, base_dir, sets, first, count, threads)[1]
                bar.update(count)
    else:
        from distributed import as_completed

        workers = max(1, len(client.scheduler_info()["workers"]))
        size = chunk_size or max(1, -(-total // (4 * workers)))
        firsts = list(range(0, total, size))
        counts = [min(size, total - first) for first in firsts]
        futures = client.map(run_chunk, [text] * len(firsts), [source] * len(firsts), [base_dir] * len(firsts),
                             [sets] * len(firsts), firsts, counts, pure=False)
        chunks = {}
        with _progress_bar(total, progress) as bar:
            for future, chunk in as_completed(futures, with_results=True):
                chunks[future.key] = chunk
                bar.update(len(chunk))
        rows = [row for future in futures for row in chunks[future.key]]
    # diverged_at, invalid_at and the reasons are empty for runs that finished
    # valid: NaN, as pandas reads results.csv.
    frame = pd.DataFrame(rows, columns=columns).astype({"diverged_at": float, "invalid_at": float})
    for text in ("stop_reason", "invalid_reason"):
        frame[text] = frame[text].replace("", float("nan"))
    return frame
