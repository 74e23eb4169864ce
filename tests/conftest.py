"""Shared test fixtures: paths of the repository and its scenes."""
import os

# Numba's TBB layer hangs at interpreter exit here (pipeline/numba_threads.py): OpenMP, else workqueue, as the stage
# packages choose; set before anything imports numba.
os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def scenes_dir() -> Path:
    return ROOT / "scenes"
