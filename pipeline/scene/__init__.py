"""Scene files: the pydantic schema, loading, validation and error reporting (ground floor).

A scene is one YAML file in SI units that configures every stage. ``load_scene(path)`` parses it with
``yaml.SafeLoader`` (a key given twice in one mapping is an error), validates it against :class:`Scene` (unknown
keys rejected with the nearest valid key suggested, booleans and non-finite numbers refused where a number is
expected, every field with unit and range, the sections without defaults required) and runs the cross-field checks:

- B050H: particles pass the blade–casing clearance c = R_C − R_B: 2 r_max < c (thesis 3.2.3); conveyor: larger
  particles are allowed (thesis 2.2), but one wedged in the clearance must stay under the overlap watch:
  2 r_max (1 − dem.max_overlap) < c;
- the CG grid satisfies thesis eq. 3.10: max(dx, dy) < Δ < w/2 − l/2 − r_max;
- the DEM roll gap exceeds the largest particle diameter and is below the roll diameter;
- the FEM gap need not be smaller than the DEM gap, but must be below the roll radius.

The checks that need a stage's own models (the DEM's time-step guard against the Rayleigh and Hertz times, the
press geometry, the FEM's settings and overfeed estimate, the CG settings) are each stage's ``preflight``, which
``rollcomp check`` runs as well.
Errors are collected into one :class:`SceneError` whose message names, for each problem, the key path, the value
given and what is allowed; the CLI prints it and exits with code 2.

Modules: ``base`` (the field with its unit), ``device``, ``materials``, ``stages`` (effect switches and stage
settings), ``model`` (:class:`Scene` and the cross-field checks), ``parse`` (loading and the messages) and
``markdown`` (docs/scenes.md's table).
"""
from __future__ import annotations

from .device import B050HDevice
from .markdown import scene_markdown
from .model import Scene
from .parse import SceneError, load_scene, parse_scene, resolved_yaml
from .stages import DemEffects, FemEffects, FemSettings

__all__ = ["Scene", "SceneError", "load_scene", "parse_scene", "scene_markdown", "resolved_yaml", "B050HDevice",
           "DemEffects", "FemEffects", "FemSettings"]
