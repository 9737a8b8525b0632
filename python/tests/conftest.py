import os
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the supercav binary built with this package."""
    return os.environ["SUPERCAV"]


@pytest.fixture(scope="session")
def source_dir() -> Path:
    return Path(os.environ["SUPERCAV_SOURCE_DIR"])
