"""``rollcomp conveyor SCENE``: one sweep point of a chapter-2 conveyor scene (or its settled bed) with the stage
``dem.scenes.conveyor.stage``; the point goes to ``--out`` (default results/<scene name>/conveyor/point.json)."""
from __future__ import annotations

from ..scene import load_scene
from ..stages import UsageError, log, results_dir
from .preflight import refuse

__all__ = ["SETTINGS_FLAGS", "cmd_conveyor"]

#: the run settings (``dem.scenes.conveyor.ConveyorSettings``) a flag overrides: flag -> type
SETTINGS_FLAGS = {"n-pitches": int, "settle-time": float, "settle-rounds": int, "transient-time": float,
                  "gather-time": float, "snapshot-interval": float, "level-window": float, "threads": int,
                  "dt": float}


def cmd_conveyor(args) -> int:
    scene = load_scene(args.scene)
    kind = getattr(scene.device, "kind", None)
    if kind != "conveyor":
        raise UsageError(f"{args.scene}: device.kind = {kind!r}; rollcomp conveyor runs device.kind 'conveyor' "
                         f"(scenes/conveyor_ch2.yaml)")
    refuse(args.scene, scene)
    from dem.scenes.conveyor import ConveyorSettings  # dem loads numba: only for a conveyor scene
    from dem.scenes.conveyor.stage import run  # dem

    names = [f.replace("-", "_") for f in SETTINGS_FLAGS]
    settings = ConveyorSettings.from_scene(scene, **{n: getattr(args, n) for n in names})
    out = args.out or results_dir(scene, args.results) / "conveyor"
    res = run(scene, out, settings=settings, fill=args.fill, epsilon=args.epsilon, omega_rpm=args.omega_rpm,
              shaft_radius=args.shaft_radius, mu_pc=args.mu_pc, settled=args.settled, settle_only=args.settle_only,
              tile=args.tile, scene_path=args.scene)
    log(f"conveyor: done -> {res.get('settled') or out}")
    return 0
