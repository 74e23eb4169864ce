"""What every stage of the chain would refuse in a scene, from the scene alone (no stage output read, nothing run),
and ``rollcomp check``: one message per problem, each ``KEY: got VALUE; what is allowed``; exit 2 when any."""
from __future__ import annotations

import importlib
import sys

from ..scene import load_scene, resolved_yaml
from ..stages import STAGES, log, module_exists

__all__ = ["preflight_problems", "SceneRefused", "refuse", "cmd_check"]


def _cg_preflight(scene) -> None:
    """The CG stage's settings check (``coarse_grain.settings.settings_from_scene(...).validate()``)."""
    from coarse_grain.settings import settings_from_scene  # coarse_grain compiles numba kernels on import

    try:
        settings_from_scene(scene)
    except ValueError as exc:
        raise ValueError(f"cg: got settings the CG stage refuses; {exc}") from None


def _conveyor_preflight(scene) -> None:
    """The chapter-2 conveyor runner's checks of its settings and geometry (dem.scenes.conveyor)."""
    from dem.scenes import conveyor  # dem loads numba: only for a conveyor scene

    conveyor.ConveyorSettings.from_scene(scene)
    conveyor.conveyor_geometry(scene)


def preflight_problems(scene, engine: str | None = None) -> list[str]:
    """Every refusal that a stage which runs this scene would make before its work, from the scene alone (no stage
    output read, nothing run): one message per problem, each ``KEY: got VALUE; what is allowed``.

    B050H scenes: the DEM (``dem.stage.preflight``: geometry, pair laws, time-step guard), the CG settings and the
    FEM (``fem.stage.preflight``: settings, overfeed estimate of a uniform inlet). Conveyor scenes (which the
    dem/cg/fem stages do not run): the conveyor runner's settings and geometry.
    """
    if getattr(scene.device, "kind", None) == "conveyor":
        checks = [("dem.scenes.conveyor", _conveyor_preflight)]
    else:
        checks = [(STAGES["dem"][0], lambda sc: importlib.import_module("dem.stage").preflight(sc, engine)),
                  (STAGES["cg"][0], _cg_preflight),
                  (STAGES["fem"][0], lambda sc: importlib.import_module("fem.stage").preflight(sc))]
    problems = []
    for module, check in checks:
        if not module_exists(module):
            continue
        try:
            check(scene)
        except ValueError as exc:
            problems += [str(p) for p in getattr(exc, "problems", None) or [exc]]
    return problems


class SceneRefused(ValueError):
    """A stage of the chain would refuse the scene (``preflight_problems``): exit code 2."""


def _refusal(source, problems: list[str]) -> str:
    n = len(problems)
    return (f"{source}: {n} problem{'s' if n != 1 else ''} a stage would refuse:\n"
            + "\n".join(f"  - {p}" for p in problems))


def refuse(source, scene, engine: str | None = None) -> None:
    """Raise :class:`SceneRefused` if any stage of the chain would refuse ``scene``: a stage command checks the
    whole chain first, so that a scene the FEM refuses does not run the DEM and the CG first."""
    problems = preflight_problems(scene, engine)
    if problems:
        raise SceneRefused(_refusal(source, problems))


def cmd_check(args) -> int:
    scene = load_scene(args.scene)
    problems = preflight_problems(scene)
    if problems:
        log(_refusal(args.scene, problems))
        return 2
    sys.stdout.write(resolved_yaml(scene))
    log(f"{args.scene}: valid scene {scene.name!r} (fidelity {scene.fidelity})")
    return 0
