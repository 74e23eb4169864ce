"""Numba's threading layer for the parallel kernels of the DEM and CG stages (ground floor).

Default: OpenMP (GNU libgomp) where Numba can load it, else ``workqueue`` (ships with Numba); TBB is never picked.
OpenMP's parallel launch costs about a microsecond, workqueue's about a hundred (its workers sleep between
launches), which with three launches a step made a second workqueue thread slow the quick scene down
(docs/performance.md). TBB hangs at interpreter exit (``tbb::finalize`` spinning) and its spinning workers make
two threads far slower than one on a loaded machine. OpenMP's workers also spin for a while between launches: on a
machine busy with other jobs (load above the core count) two threads are slower than one; there, run with
``dem.threads: 1`` or ``NUMBA_THREADING_LAYER=workqueue``. A user's own ``NUMBA_THREADING_LAYER`` is respected.
"""
from __future__ import annotations

import os

__all__ = ["use_safe_threading_layer", "DEFAULT_PRIORITY"]

DEFAULT_PRIORITY = ["omp", "workqueue", "tbb"]   # Numba wants all three; workqueue always loads


def use_safe_threading_layer() -> str:
    """Select the first loadable layer of :data:`DEFAULT_PRIORITY` unless ``NUMBA_THREADING_LAYER`` is set;
    returns the layer requested (``"default"`` = the priority list; Numba loads it at the first parallel launch).

    Must run before the first parallel kernel executes (it does: the stage packages call it on import)."""
    import numba  # numba: loaded by the stage that calls this, not by every importer of the ground floor

    if not os.environ.get("NUMBA_THREADING_LAYER"):
        numba.config.THREADING_LAYER = "default"
        if not os.environ.get("NUMBA_THREADING_LAYER_PRIORITY"):
            numba.config.THREADING_LAYER_PRIORITY = list(DEFAULT_PRIORITY)
    return numba.config.THREADING_LAYER
