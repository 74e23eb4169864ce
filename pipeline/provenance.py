"""Provenance of every output file: package version, git commit, times, host-independent.

Ground floor: imports no stage.
"""
from __future__ import annotations

import datetime as _dt
import subprocess
from functools import lru_cache
from importlib.metadata import version
from pathlib import Path

__all__ = ["package_version", "git_commit", "utc_now"]


def package_version() -> str:
    """Installed version of rollcomp (``importlib.metadata``), or ``"unknown"``."""
    try:
        return version("rollcomp")
    except Exception:  # not installed (running from a plain checkout)
        return "unknown"


@lru_cache(maxsize=1)
def git_commit() -> str:
    """Commit of the source tree this package runs from (``+dirty`` if modified), or ``"unknown"``."""
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
        return sha + ("+dirty" if dirty else "")
    except Exception:
        return "unknown"


def utc_now() -> str:
    """Current UTC time, ISO 8601 with seconds."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
