"""Finds the build the tests run against, so that a plain

    python3 -m pytest python/tests

works from the source tree after `make build`. The build folder is `build/` at
the top of the source tree unless SUPERCAV_BUILD_DIR names another; SUPERCAV
overrides the binary and SUPERCAV_SOURCE_DIR the source tree (ctest sets all three).
"""

import os
import sys
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SUPERCAV_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD_DIR = Path(os.environ.get("SUPERCAV_BUILD_DIR", SOURCE_DIR / "build"))
CLI = Path(os.environ.get("SUPERCAV", BUILD_DIR / "apps" / "supercav"))

# Figures render without a display; this must precede the first pyplot import.
os.environ.setdefault("MPLBACKEND", "Agg")
if not (BUILD_DIR / "python" / "supercav").is_dir():
    sys.exit(f"python/tests: no built package in {BUILD_DIR}/python: run `make build` "
             "or set SUPERCAV_BUILD_DIR to the build folder")
sys.path.insert(0, str(BUILD_DIR / "python"))


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the supercav binary built with this package."""
    if not CLI.is_file():
        pytest.fail(f"no supercav binary at {CLI}: build it or set SUPERCAV")
    return str(CLI)


@pytest.fixture(scope="session")
def source_dir() -> Path:
    return SOURCE_DIR


@pytest.fixture(scope="session")
def python_env() -> dict:
    """Environment for a child `python3 -m supercav...` that imports this build."""
    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(BUILD_DIR / "python"),
                                                                     os.environ.get("PYTHONPATH")])))
