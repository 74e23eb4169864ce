"""Shared test fixtures: paths of the repository and its scenes."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def scenes_dir() -> Path:
    return ROOT / "scenes"
