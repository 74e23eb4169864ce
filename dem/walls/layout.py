"""Compiled wall arrays: the flat, Numba-friendly layout shared by every wall kernel.

``WallSet.compile()`` returns a :class:`WallArrays`: a Numba StructRef (one reference-counted object) holding NumPy
arrays (structure of arrays, one row per wall ``w``; no Python objects). Every kernel takes it as its first argument.
A StructRef, not a namedtuple: Numba increfs every member of a tuple argument at each call, which cost ~1 µs per call
for these 32 arrays (measured), against ~15 ns for the StructRef. All lengths in m, times in s, angles in rad,
angular velocities in rad/s.

Per wall ``w`` (``nw`` walls):

=================  ====================  =====================================================================
array              shape / dtype          meaning
=================  ====================  =====================================================================
``kind``           (nw,) int64            shape code: ``PLANE``, ``RECTANGLE``, ``REVOLUTION``, ``SOLID_CYLINDER``,
                                          ``HELICOID``, ``MESH`` (constants in this module)
``material``       (nw,) int64            material index (into the DEM material tables)
``origin``         (nw, 3) float64        origin of the shape frame, body frame (= world frame at t = 0), m
``basis``          (nw, 3, 3) float64     rows u, v, a: orthonormal shape frame, a = normal / axis, u x v = a
``par``            (nw, NPAR) float64     shape parameters (layout per kind below)
``rot_c``          (nw, 3) float64        a point on the rotation axis (body frame; it translates with the wall)
``rot_k``          (nw, 3) float64        unit rotation axis (rotation by +θ is right-handed about it)
``sched_t``        (nw, MAXSEG) float64   start times of the piecewise-constant ω schedule, ascending
``sched_w``        (nw, MAXSEG) float64   ω of each segment, rad/s (ω = 0 and θ = 0 before the first start)
``sched_th``       (nw, MAXSEG) float64   θ at each segment start (integrated schedule), rad
``sched_n``        (nw,) int64            number of used segments (0: the wall does not rotate)
``vel``            (nw, 3) float64        translation velocity, m/s
``trans_t0``       (nw,) float64          time from which ``vel`` applies
``trans_off``      (nw, 3) float64        displacement at ``trans_t0``; displacement d(t) = off + vel (t - t0)
``active``         (nw, 2) float64        [t_on, t_off): the wall acts only for t_on <= t < t_off
``spin_radius``    (nw,) float64          largest distance of the surface from the rotation axis (inf if unbounded)
``spin_sym``       (nw,) int64            1 if the shape is invariant under its own rotation (distance field static)
``mesh_id``        (nw,) int64            index into the mesh tables below, -1 for analytic walls
=================  ====================  =====================================================================

Shape parameters ``par[w]`` (local coordinates x = (p-o).u, y = (p-o).v, z = (p-o).a, ρ = sqrt(x²+y²)):

* ``PLANE``: half-space z >= 0 is the particle side; no parameters.
* ``RECTANGLE``: |x| <= par[0], |y| <= par[1] in the plane z = 0; two-sided thin plate.
* ``REVOLUTION``: surface swept by the meridian segment (ρ, z) from (par[0], par[1]) to (par[2], par[3]) about a;
  cylinder (ρ0 = ρ1), cone/hopper frustum, disc/annulus (z0 = z1); two-sided thin shell. par[4] = ±1 orients the
  normal used only when the centre lies exactly on the surface (+1: the side (dz, -dρ) of the segment direction);
  par[5] = φ_lo, par[6] = span: the surface covers φ ∈ [φ_lo, φ_lo + span] (span = 2π: full revolution).
* ``SOLID_CYLINDER`` (rolls): solid ρ <= par[0], |z| <= par[1].
* ``HELICOID`` (screw flight): the solid swept by the meridian rectangle [R_S, R_B] x [-t/2, t/2] along the centre
  helix z_h(ψ) = par[6] + par[3] ψ for ψ in [par[4], par[5]]; par = [R_S, R_B, t/2, λ = ±pitch/2π, ψ_s, ψ_e, z_ref].
* ``MESH``: triangles in the body frame, no frame transform (origin 0, basis identity).

Mesh tables (concatenated over all mesh walls; ``m = mesh_id[w]``):

=================  ====================  =====================================================================
``tri_x``          (ntri, 3, 3) float64   vertex coordinates of each triangle (body frame), m
``tri_v``          (ntri, 3) int64        global vertex ids (coincident vertices merged at compile time)
``tri_patch``      (ntri,) int64          smooth-patch id (history key, see dem.walls.mesh)
``mesh_tri0``      (nm,) int64            first triangle of mesh m; ``mesh_ntri`` (nm,) its count
``grid_lo``        (nm, 3) float64        lower corner of the triangle grid; ``grid_h`` (nm,) cell size, m
``grid_n``         (nm, 3) int64          cells per axis; ``grid_c0`` (nm,) offset of mesh m's cells
``cell_start``     (ncell + nm,) int64    CSR: cell c of mesh m lists ``cell_items[cell_start[g]:cell_start[g+1]]``
                                          with g = grid_c0[m] + c + m (one extra entry per mesh)
``cell_items``     (nitems,) int64        global triangle indices
``cell_far``       (ncell,) int64         Chebyshev cell distance to the nearest occupied cell (capped)
``mesh_lo/hi``     (nm, 3) float64        bounding box of mesh m (body frame)
``tri_cell0``      (ntri, 3) int64        first grid cell (i, j, k) of each triangle's cell range (dedupe in queries)
=================  ====================  =====================================================================

The arrays are mutable: ``set_omega``, ``set_active`` and ``set_velocity`` (dem.walls.motion) edit them in place
between steps, so a compiled force kernel sees the change without recompiling.
"""
from __future__ import annotations

from numba import njit
from numba.core import types
from numba.experimental import structref

__all__ = ["WallArrays", "WallArraysType", "FIELDS", "PLANE", "RECTANGLE", "REVOLUTION", "SOLID_CYLINDER", "HELICOID", "MESH",
           "KIND_NAMES", "NPAR", "MAXSEG", "WallInputError"]

PLANE = 0
RECTANGLE = 1
REVOLUTION = 2
SOLID_CYLINDER = 3
HELICOID = 4
MESH = 5
KIND_NAMES = {PLANE: "plane", RECTANGLE: "rectangle", REVOLUTION: "revolution", SOLID_CYLINDER: "solid_cylinder",
              HELICOID: "helicoid", MESH: "mesh"}

NPAR = 8
MAXSEG = 32

FIELDS = ("kind", "material", "origin", "basis", "par", "rot_c", "rot_k", "sched_t", "sched_w", "sched_th",
          "sched_n", "vel", "trans_t0", "trans_off", "active", "spin_radius", "spin_sym", "mesh_id",
          "tri_x", "tri_v", "tri_patch", "mesh_tri0", "mesh_ntri", "grid_lo", "grid_h", "grid_n", "grid_c0",
          "cell_start", "cell_items", "cell_far", "mesh_lo", "mesh_hi", "tri_cell0")



@structref.register
class WallArraysType(types.StructRef):
    """Numba type of :class:`WallArrays`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class WallArrays(structref.StructRefProxy):
    """Compiled walls (fields: ``FIELDS``, see the module docstring); build with ``WallSet.compile()``.

    Python-side attribute access returns the very arrays held by the StructRef (edit them in place)."""

    def __new__(cls, *args, **kwargs):
        if kwargs:
            args = tuple(args) + tuple(kwargs[f] for f in FIELDS[len(args):])
        if len(args) != len(FIELDS):
            raise TypeError(f"WallArrays needs {len(FIELDS)} arrays ({', '.join(FIELDS)})")
        obj = _make(*args)
        obj._arrays = dict(zip(FIELDS, args))
        return obj


structref.define_constructor(WallArrays, WallArraysType, list(FIELDS))
structref.define_boxing(WallArraysType, WallArrays)


def _field(name):
    def get(self):
        try:
            return self._arrays[name]
        except AttributeError:  # an instance boxed from jit code: ask the jit getter
            return _getters[name](self)
    return property(get)


_getters = {}
for _f in FIELDS:
    setattr(WallArrays, _f, _field(_f))
    exec(f"def _g(s):\n    return s.{_f}\n", globals())
    _getters[_f] = njit(_g)  # noqa: F821 (defined by exec), compiled only if ever used
del _f


@njit(cache=True)
def _make(*args):
    return WallArrays(*args)


class WallInputError(ValueError):
    """Bad wall input: the message names the parameter, the value and what is allowed."""
