"""Numba's threading layer for the parallel kernels of the DEM and CG stages (ground floor).

Numba picks TBB when a system ``libtbb`` is present (Debian's LIGGGHTS package pulls it in). With TBB we measured
(a) a hang at interpreter exit, in ``tbb::finalize`` spinning in ``sched_yield`` after the work was done (pytest
printed its summary and never exited), and (b) 2-thread runs up to 50x slower than 1 thread on a loaded machine
(spin-waiting workers). The ``workqueue`` layer ships with Numba, needs no system library and waits on semaphores.
A user's own ``NUMBA_THREADING_LAYER`` is respected.
"""
from __future__ import annotations

import os

__all__ = ["use_safe_threading_layer", "DEFAULT_LAYER"]

DEFAULT_LAYER = "workqueue"


def use_safe_threading_layer() -> str:
    """Select :data:`DEFAULT_LAYER` unless ``NUMBA_THREADING_LAYER`` is set; returns the layer in force.

    Must run before the first parallel kernel executes (it does: the stage packages call it on import)."""
    import numba

    if not os.environ.get("NUMBA_THREADING_LAYER"):
        numba.config.THREADING_LAYER = DEFAULT_LAYER
    return numba.config.THREADING_LAYER
