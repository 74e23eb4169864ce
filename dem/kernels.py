"""The time-step loop: velocity Verlet, contact forces, automatic neighbour rebuilds, run-time watch.

Built per scene by :func:`make_stepper` from compile-time choices (contact model, periodic axis, walls present), so
no disabled effect is branched on per contact.

Velocity Verlet (translation and rotation of spheres, as LIGGGHTS ``fix nve/sphere``), per step:

    v += (dt/2) F/m,  ω += (dt/2) T/I,  x += dt v       (I = (2/5) m r²)
    [rebuild lists if needed]  F, T = contact forces + m g   at t + dt
    v += (dt/2) F/m,  ω += (dt/2) T/I

Rebuild criterion (skin s): d₁ + d₂ > s, or d₁ + V_wall (t − t_build) > s, with d₁ ≥ d₂ the two largest
displacements |x − x_build| (no two particles can have closed more than d₁ + d₂) and V_wall an upper bound of the
walls' approach speed. Between builds a wall candidate whose gap at the build exceeds |x − x_build| + V_wall
(t − t_build) cannot touch, and its surface is not evaluated.

Parallel force loop: half list split into per-thread chunks of equal entry counts; each chunk accumulates into its
own force/torque buffer, summed in a second pass (race-free, and deterministic for a given thread count).
Particle–wall contacts are computed per particle in the second pass (each particle owned by one thread).
"""
from __future__ import annotations

import importlib
import re
from pathlib import Path

from .codegen import load_variant
from .contact.compose import pair_body, pair_header

__all__ = ["make_stepper", "MAX_WALL_CONTACTS", "STATUS_OK", "STATUS_OVERLAP", "STATUS_NONFINITE",
           "STATUS_STOP"]

MAX_WALL_CONTACTS = 4      # contact slots per (particle, wall) candidate (mesh face/edge/vertex sub-contacts)
STATUS_OK = 0
STATUS_OVERLAP = 1
STATUS_NONFINITE = 2
STATUS_STOP = 3


_NO_WALLS = """
@njit(cache=True)
def w_contacts(walls, w, t, px, py, pz, r, out_overlap, out_normal, out_vwall, out_key):
    return 0


@njit(cache=True)
def w_distance(walls, w, t, px, py, pz):
    return np.inf


@njit(cache=True)
def w_active(walls, w, t):
    return False


@njit(cache=True)
def w_material(walls, w):
    return 0
"""

#: the template's stand-in bindings of the compile-time names, replaced by the scene's header
_BUILD_TIME_NAMES = re.compile(r"^# --- build-time names:.*?^# --- end of build-time names ---\n", re.S | re.M)

_WALLS = ("from {mod} import wall_contacts as w_contacts, wall_distance as w_distance, "
          "wall_is_active as w_active, wall_material as w_material\n")


def make_stepper(model, periodic: bool, walls: str | None):
    """Generated module of one scene variant with ``rebuild``, ``forces``, ``advance`` (and helpers).

    ``model``: :class:`dem.contact.ContactModel`; ``periodic``: minimum image along z; ``walls``: the scene has
    walls: the module providing the wall kernels (``"dem.walls"``, or ``"dem.plane_standin"``), or None (no-op
    stand-ins: the wall pass then costs one comparison per particle).
    """
    header = ("import numpy as np\n" + pair_header(model) + pair_body()
              + f"\nPERIODIC = {bool(periodic)}\nMAX_WALL_CONTACTS = {MAX_WALL_CONTACTS}\n"
              + (_WALLS.format(mod=walls) if walls else _NO_WALLS))
    here = Path(__file__).parent
    template, cut = _BUILD_TIME_NAMES.subn("", (here / "_step_template.py").read_text(), count=1)
    if cut != 1:
        raise RuntimeError("dem/_step_template.py: the build-time names block (its two marker lines) is missing")
    body = template + "\n" + (here / "neighbour.py").read_text().replace("from __future__ import annotations\n", "")
    deps = [here / "neighbour.py", *sorted((here / "contact").glob("*.py"))]
    if walls:
        mod = importlib.import_module(walls)
        src = Path(mod.__file__)
        deps += sorted(src.parent.rglob("*.py")) if src.name == "__init__.py" else [src]
    return load_variant("step", header, body, deps)
