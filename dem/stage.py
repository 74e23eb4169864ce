"""The DEM stage: ``run(scene, outdir, ...)`` -> metrics dict; writes particles.h5, throughput.h5, metrics.json.

For ``device.kind: b050h`` with the Numba engine it runs :class:`dem.scenes.phases.B050HRun` (loading, transient,
steady state, gathering). ``engine="liggghts"`` delegates to ``dem.liggghts`` if that package provides a scene
runner (``dem.liggghts.run_scene(scene, outdir, np=..., dry_run=...)``); otherwise it is refused with a
ValueError. Progress lines go to standard error.
"""
from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["run", "StageError"]


class StageError(ValueError):
    """The DEM stage cannot run this scene as asked (names the key, the value and what is allowed)."""


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run(scene, outdir, *, engine: str | None = None, np: int | None = None, dry_run: bool = False,
        progress: bool | None = True) -> dict:
    """Run the DEM of ``scene`` into ``outdir``; returns the metrics (also in ``outdir/metrics.json``)."""
    engine = engine or scene.dem.engine
    outdir = Path(outdir)
    if engine == "liggghts":
        import dem.liggghts as L  # noqa: PLC0415
        runner = getattr(L, "run_scene", None)
        if runner is None:
            raise StageError("dem.engine = 'liggghts': the LIGGGHTS scene runner (dem.liggghts.run_scene) is not "
                             "built yet; use engine 'numba'")
        return runner(scene, outdir, np=np, dry_run=dry_run)
    if engine != "numba":
        raise StageError(f"dem.engine = {engine!r}; allowed 'numba' or 'liggghts'")
    if dry_run:
        raise StageError("--dry-run writes a LIGGGHTS deck; it needs --engine liggghts")
    kind = getattr(scene.device, "kind", None)
    if kind != "b050h":
        raise StageError(f"device.kind = {kind!r}: the DEM stage runs 'b050h' scenes; the chapter-2 conveyor "
                         "scene is not built yet")
    from .scenes.phases import B050HRun  # noqa: PLC0415

    import os  # noqa: PLC0415
    if progress and os.environ.get("ROLLCOMP_PROGRESS") == "log":
        progress = False
    return B050HRun(scene, outdir, progress=None if progress else False, log=_log).run()
