"""Numba's threading layer for the parallel kernels of the DEM and CG stages (ground floor).

Default: OpenMP (GNU libgomp) where Numba can load it, else ``workqueue`` (ships with Numba); TBB is never picked.
Measured on the idle 2-core machine (2026-12-12, third session):

* cost of one parallel launch: OpenMP 0.5 µs (1 thread) / 1.4 µs (2 threads); workqueue 83 / 100 µs (its workers
  sleep on a semaphore between launches); OpenMP with ``OMP_WAIT_POLICY=passive`` 14 µs with 2 threads;
* 2 500 steps of the quick scene (5 292 particles, 3 launches per step plus ~6 per rebuild), 2 threads:
  OpenMP 3.90 s, workqueue 6.76 s, where one thread takes 5.2–5.6 s: with workqueue the second thread made the
  run slower; the 20 000-sphere bed, 2 threads: OpenMP 0.085, workqueue 0.131 µs per particle-step.

TBB is left out: we measured (a) a hang at interpreter exit, in ``tbb::finalize`` spinning in ``sched_yield``
after the work was done (pytest printed its summary and never exited), and (b) 2-thread runs up to 50x slower than
1 thread on a loaded machine (spin-waiting workers). OpenMP's workers also spin for a while between launches:
on a machine busy with other jobs (load above the core count) 2 threads are slower than 1 — there, run with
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
