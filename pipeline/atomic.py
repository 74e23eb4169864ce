"""Atomic writes: a file appears under its final name complete or not at all (architecture principle 5).

The data go to a temporary file next to the target, ``.<stem>.tmp-<pid><suffix>`` (same folder, so the rename
stays on one file system; same suffix, for writers that pick the format from it: ``np.savez``, Matplotlib, meshio),
which ``os.replace`` then renames to the target in one step. If the writer raises, the temporary file is removed
and an older target is left as it was.
"""
from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "write_text", "write_bytes", "write_json"]


@contextlib.contextmanager
def atomic_path(path) -> Iterator[Path]:
    """A temporary path for writers that take a file name (h5py, ``np.savez``, ``savefig``, PIL): renamed to
    ``path`` when the block ends, removed when it raises. The parent folder is made."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path, data: bytes) -> Path:
    """``data`` to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path, text: str) -> Path:
    """``text`` (UTF-8) to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_json(path, obj, indent: int = 2, **dump) -> Path:
    """``obj`` as JSON (a final newline; ``default=float`` unless ``dump`` says otherwise: NumPy scalars) to
    ``path`` atomically; returns ``path``."""
    dump.setdefault("default", float)
    return write_text(path, json.dumps(obj, indent=indent, **dump) + "\n")
