"""How the engine sees walls: the compiled wall data plus four @njit functions (agreed API with ``dem.walls``).

* ``contacts(walls, w, t, px, py, pz, r, out_overlap, out_normal, out_vwall, out_key) -> n`` contacts of wall w
  with a sphere (overlap > 0 m, unit normal from wall to particle, wall surface velocity m/s, integer sub-key
  for the history, e.g. 0 for an analytic wall; at most ``len(out_overlap)`` = MAX_WALL_CONTACTS);
* ``distance(walls, w, t, px, py, pz) -> float`` lower bound of the centre-to-surface distance (m);
* ``is_active(walls, w, t) -> bool``; ``material(walls, w) -> int`` (index into the MaterialTable).

``speed_bound`` (m/s) bounds the walls' surface speed; the engine adds V (t − t_build) to the rebuild criterion.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["WallBinding", "bind_wallset"]


@dataclass
class WallBinding:
    data: Any                 # numba-friendly compiled wall data
    n_walls: int
    contacts: Callable
    distance: Callable
    is_active: Callable
    material: Callable
    speed_bound: float = 0.0  # m/s
    materials: tuple = ()     # material index of each wall (time-step guard)


def bind_wallset(wallset, speed_bound: float | None = None) -> WallBinding:
    """Bind a ``dem.walls.WallSet`` (the walls engineer's builder) to the engine API."""
    import dem.walls as W  # noqa: PLC0415  (owned by the walls engineer)

    data = wallset.compile()
    n = int(getattr(wallset, "n_walls", None) or len(wallset))
    if speed_bound is None:
        sb = getattr(wallset, "max_surface_speed", None)
        speed_bound = float(sb() if callable(sb) else (sb or 0.0))
    mats = tuple(int(W.wall_material(data, w)) for w in range(n))
    return WallBinding(data, n, W.wall_contacts, W.wall_distance, W.wall_is_active, W.wall_material,
                       float(speed_bound), mats)
