"""The DEM stage: ``run(scene, outdir, ...)`` -> metrics dict; writes particles.h5, throughput.h5, metrics.json.

For ``device.kind: b050h`` with the Numba engine it runs :class:`dem.scenes.phases.B050HRun` (loading, transient,
steady state, gathering). ``engine="liggghts"`` delegates to ``dem.liggghts`` if that package provides a scene
runner (``dem.liggghts.run_scene(scene, outdir, np=..., dry_run=...)``); otherwise it is refused with a
ValueError. Progress lines go to standard error.

:func:`preflight` runs every check the stage makes before its work (device kind, press geometry, pair laws, the
time-step guard) from the scene alone; ``run`` calls it first and ``rollcomp check`` calls it too, so the two cannot
disagree. Its messages name scene keys.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from .materials import DemInputError
from .scenes.b050h import GeometryError, b050h_geometry
from .scenes.phases import B050HRun, materials_of
from .timestep import HERTZ_FRACTION, RAYLEIGH_FRACTION, check_dt, time_scales

__all__ = ["run", "preflight", "StageError"]


class StageError(ValueError):
    """The DEM stage cannot run this scene as asked (names the key, the value and what is allowed)."""


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def preflight(scene, engine: str | None = None) -> None:
    """Raise :class:`StageError` if the stage would refuse ``scene``; the message reads ``KEY: got VALUE; what is
    allowed`` with KEY a scene key.

    Checks, cheapest first: the engine, the device kind, the B050H geometry
    (:func:`dem.scenes.b050h.b050h_geometry`), ``dem.max_overlap`` < 1, the pair laws and, for the Numba engine,
    the time-step guard (:mod:`dem.timestep`) on the smallest particle the scene allows, r_P (1 - polydispersity),
    at the impact-speed bound of the run.
    """
    engine = engine or scene.dem.engine
    if engine not in ("numba", "liggghts"):
        raise StageError(f"dem.engine: got {engine!r}; allowed 'numba' or 'liggghts'")
    kind = getattr(scene.device, "kind", None)
    if engine == "numba" and kind != "b050h":
        raise StageError(f"device.kind: got {kind!r}; the DEM stage runs 'b050h' scenes (the chapter-2 conveyor "
                         "runs through dem.scenes.conveyor, the workflow's conveyor rules)")
    if kind != "b050h":
        return
    try:
        g = b050h_geometry(scene)
    except GeometryError as exc:
        raise StageError(str(exc)) from None
    if engine != "numba":
        return
    d = scene.dem
    if not d.max_overlap < 1:
        raise StageError(f"dem.max_overlap: got {d.max_overlap!r}; must be < 1 (a fraction of the smaller radius)")
    if scene.effects.dem.cohesion == "elastoplastic":
        for key in ("cohesion", "cohesion_wall"):
            law = getattr(scene.contacts, key)
            if law is not None and not law.phi <= 1:
                raise StageError(f"contacts.{key}.phi: got {law.phi!r}; the elasto-plastic law allows 0 < phi <= 1 "
                                 "(plasticity depth, eq. 4.2)")
    try:
        mats = materials_of(scene).compile()
    except DemInputError as exc:
        raise StageError(f"contacts: got a pair law the engine refuses; {exc}") from None
    v_max = max(1.0, 2 * abs(g.omega_screw) * g.R_B, 2 * g.omega_roll * g.R)   # as B050HRun._setup
    t_r, t_h = time_scales([scene.particles.r_min], [0], mats, [1], v_max)
    limit = check_dt(d.dt, t_r, t_h, override=True)
    if d.dt > limit and not d.dt_override:
        ok = float(f"{limit:.2g}")
        if ok > limit:
            ok = float(f"{limit * 0.9:.2g}")
        what = "contact time of the cohesive law" if scene.effects.dem.cohesion == "elastoplastic" else \
            "Hertz contact time"
        raise StageError(
            f"dem.dt: got {d.dt:.3g} s; above the time-step guard: the smallest particle (r_min = "
            f"{scene.particles.r_min:.4g} m) has the Rayleigh time t_R = {t_r:.3g} s (limit {RAYLEIGH_FRACTION:g} "
            f"t_R) and the {what} t_H = {t_h:.3g} s at {v_max:.3g} m/s (limit {HERTZ_FRACTION:g} t_H); use dem.dt "
            f"<= {ok:.2g} s, a softer particles.youngs_modulus, or set dem.dt_override: true to run anyway")


def run(scene, outdir, *, engine: str | None = None, np: int | None = None, dry_run: bool = False,
        progress: bool | None = True) -> dict:
    """Run the DEM of ``scene`` into ``outdir``; returns the metrics (also in ``outdir/metrics.json``)."""
    engine = engine or scene.dem.engine
    outdir = Path(outdir)
    preflight(scene, engine)
    if engine == "liggghts":
        import dem.liggghts as L  # the LIGGGHTS back end: only for dem.engine liggghts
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
    if progress and os.environ.get("ROLLCOMP_PROGRESS") == "log":
        progress = False
    return B050HRun(scene, outdir, progress=None if progress else False, log=_log).run()
