# Shared definitions: the validated scene, its results folder, and the scene sections each stage depends on.
import json
import shlex
import sys

from pipeline.scene import SceneError, load_scene

include: "logged.smk"   # every rule file that includes this one may wrap its command in logged()

try:
    SCENE = load_scene(config["scene"])
except SceneError as exc:
    sys.exit(str(exc))
SCENE_FILE = shlex.quote(config["scene"])
R = f"results/{SCENE.name}"
ROLLCOMP = "rollcomp --results results"
_DUMP = SCENE.model_dump(mode="json")


def scene_values(*paths, exclude=()):
    """The scene values at the given dotted key paths, as one canonical JSON string (a rule's params);
    ``exclude``: dotted paths below them that the rule does not read."""
    import copy

    dump = copy.deepcopy(_DUMP)
    for path in exclude:
        node, parts = dump, path.split(".")
        for part in parts[:-1]:
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(parts[-1], None)
    out = {}
    for path in paths:
        node = dump
        for part in path.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        out[path] = node
    return json.dumps(out, sort_keys=True)


# What each stage reads from the scene (upstream values reach a stage through its input files).
DEM_VALUES = scene_values("seed", "gravity", "device", "particles", "walls", "contacts", "effects.dem", "dem",
                          "cg.width_factor", "cg.plane_z", exclude=("device.rolls.gap_fem", "dem.checkpoint_interval"))
CG_VALUES = scene_values("cg", "device.screw.omega_rpm", "device.screw.rotation", "device.planes")
FEM_VALUES = scene_values("fem", "effects.fem", "device.rolls", "device.planes.z1", "particles.density")
FIG_VALUES = scene_values("name", "fidelity", "description")
