"""``WallSet``: Python-side builder of a device's walls; ``compile()`` packs them into :class:`WallArrays`.

Every ``add_*`` returns the wall index w and accepts
    material=int               material index (wall row of the DEM material tables),
    rotation=(axis_point, axis_dir, omega)   rigid rotation about the axis; omega in rad/s, a constant or a
                               piecewise-constant schedule (times, omegas) (s, rad/s); θ = 0 at the first time,
    velocity=(vx, vy, vz)      constant translation (m/s) from t = 0,
    active=(t_on, t_off)       the wall acts only for t_on <= t < t_off (s),
    name=str                   a label (STL export, messages).
Coordinates in m in the world frame at t = 0 (architecture: z along the screw axis, y up).
"""
from __future__ import annotations

import math
import os

import numpy as np

from .layout import (HELICOID, MAXSEG, MESH, NPAR, PLANE, RECTANGLE, REVOLUTION, SOLID_CYLINDER, WallArrays,
                     WallInputError)
from .mesh_build import prepare_mesh
from .frames import frame_from_axis, helicoid_param, revolution_segment
from .triangulate import triangulate

__all__ = ["WallSet"]


def _vec3(name, value):
    try:
        a = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise WallInputError(f"{name} = {value!r}, must be 3 numbers") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise WallInputError(f"{name} = {value!r}, must be 3 finite numbers")
    return a


def _unit(name, value):
    a = _vec3(name, value)
    n = np.linalg.norm(a)
    if n == 0.0:
        raise WallInputError(f"{name} = {value!r}, must be a non-zero direction")
    return a / n


def _pos(name, value, allow_zero=False):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise WallInputError(f"{name} = {value!r}, must be a number") from None
    if not math.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        raise WallInputError(f"{name} = {value!r}, must be {'>= 0' if allow_zero else '> 0'} (m)")
    return x


def _num(name, value):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise WallInputError(f"{name} = {value!r}, must be a number") from None
    if not math.isfinite(x):
        raise WallInputError(f"{name} = {value!r}, must be finite")
    return x


def _phi_range(shape, phi_range):
    """(φ_lo, span) of an angular extent (rad); None: the full revolution."""
    if phi_range is None:
        return None
    try:
        lo, hi = (float(x) for x in phi_range)
    except (TypeError, ValueError):
        raise WallInputError(f"{shape}: phi_range = {phi_range!r}, must be (phi_from, phi_to) in rad") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < hi - lo <= 2 * math.pi):
        raise WallInputError(f"{shape}: phi_range = {phi_range!r}; need 0 < phi_to - phi_from <= 2 pi")
    return lo, hi


class WallSet:
    """Builder of analytic and triangle-mesh walls; see the module docstring."""

    def __init__(self):
        self._walls: list[dict] = []

    def __len__(self):
        return len(self._walls)

    @property
    def walls(self):
        """The wall specifications (list of dicts: kind, shape, params, motion), in index order."""
        return list(self._walls)

    # ---------------------------------------------------------------- common
    def _add(self, shape, kind, params, origin, basis, par, *, material, rotation, velocity, active, name,
             mesh=None):
        try:
            mat = int(material)
        except (TypeError, ValueError):
            raise WallInputError(f"{shape}: material = {material!r}, must be an integer index >= 0") from None
        if mat != material or mat < 0:
            raise WallInputError(f"{shape}: material = {material!r}, must be an integer index >= 0")
        rot = None
        if rotation is not None:
            try:
                c, k, om = rotation
            except (TypeError, ValueError):
                raise WallInputError(f"{shape}: rotation = {rotation!r}, must be (axis_point, axis_dir, omega)") \
                    from None
            c = _vec3(f"{shape}: rotation axis_point", c)
            k = _unit(f"{shape}: rotation axis_dir", k)
            if np.ndim(om) == 0:
                times = np.array([0.0])
                omegas = np.array([_num(f"{shape}: rotation omega", om)])
            else:
                try:
                    times, omegas = (np.asarray(x, dtype=float).reshape(-1) for x in om)
                except (TypeError, ValueError):
                    raise WallInputError(f"{shape}: rotation omega = {om!r}, must be a number or (times, omegas)") \
                        from None
                if (times.shape != omegas.shape or times.size == 0 or times.size > MAXSEG
                        or not np.all(np.isfinite(times)) or not np.all(np.isfinite(omegas))
                        or np.any(np.diff(times) <= 0)):
                    raise WallInputError(f"{shape}: rotation schedule (times, omegas) = {om!r}: need equal lengths "
                                         f"1..{MAXSEG}, finite values, strictly increasing times")
            rot = (c, k, times, omegas)
        vel = np.zeros(3) if velocity is None else _vec3(f"{shape}: velocity", velocity)
        if active is None:
            act = (-math.inf, math.inf)
        else:
            try:
                act = (float(active[0]), float(active[1]))
            except (TypeError, ValueError, IndexError):
                raise WallInputError(f"{shape}: active = {active!r}, must be (t_on, t_off) in s") from None
            if math.isnan(act[0]) or math.isnan(act[1]) or act[1] < act[0]:
                raise WallInputError(f"{shape}: active = {active!r}, need t_on <= t_off")
        par_full = np.zeros(NPAR)
        par_full[: len(par)] = par
        self._walls.append(dict(shape=shape, kind=kind, params=params, origin=np.asarray(origin, float),
                                basis=np.asarray(basis, float), par=par_full, material=mat, rotation=rot,
                                velocity=vel, active=act, name=name or f"{shape}{len(self._walls)}", mesh=mesh))
        return len(self._walls) - 1

    # ---------------------------------------------------------------- shapes
    def add_plane(self, point, normal, *, material=0, rotation=None, velocity=None, active=None, name=None,
                  extent=1.0):
        """Infinite plane through ``point``; particles on the ``normal`` side (half-space). ``extent`` (m) is the
        side of the square used for STL export only."""
        p = _vec3("plane point", point)
        n = _unit("plane normal", normal)
        u, v, a = frame_from_axis(n)
        params = dict(point=p, normal=n, extent=_pos("plane extent", extent))
        return self._add("plane", PLANE, params, p, np.stack([u, v, a]), [], material=material, rotation=rotation,
                         velocity=velocity, active=active, name=name)

    def add_rectangle(self, corner, edge1, edge2, *, material=0, rotation=None, velocity=None, active=None,
                      name=None):
        """Finite two-sided rectangle spanned by the perpendicular edge vectors ``edge1``, ``edge2`` from
        ``corner`` (m); its normal is edge1 x edge2."""
        c = _vec3("rectangle corner", corner)
        e1 = _vec3("rectangle edge1", edge1)
        e2 = _vec3("rectangle edge2", edge2)
        l1, l2 = np.linalg.norm(e1), np.linalg.norm(e2)
        if l1 == 0 or l2 == 0 or abs(e1 @ e2) > 1e-9 * l1 * l2:
            raise WallInputError(f"rectangle edges {edge1!r}, {edge2!r}: must be non-zero and perpendicular")
        u, v = e1 / l1, e2 / l2
        a = np.cross(u, v)
        params = dict(corner=c, edge1=e1, edge2=e2)
        return self._add("rectangle", RECTANGLE, params, c + 0.5 * (e1 + e2), np.stack([u, v, a]),
                         [0.5 * l1, 0.5 * l2], material=material, rotation=rotation, velocity=velocity,
                         active=active, name=name)

    def add_box_faces(self, lo, hi, *, faces=("x-", "x+", "y-", "y+", "z-", "z+"), material=0, rotation=None,
                      velocity=None, active=None, name=None):
        """Rectangles on the chosen faces of the axis-aligned box [lo, hi] (m); returns the list of indices.
        Face normals point into the box."""
        lo = _vec3("box lo", lo)
        hi = _vec3("box hi", hi)
        if np.any(hi <= lo):
            raise WallInputError(f"box: lo = {lo.tolist()}, hi = {hi.tolist()}; need hi > lo on every axis")
        out = []
        E = np.eye(3)
        for f in faces:
            if f not in ("x-", "x+", "y-", "y+", "z-", "z+"):
                raise WallInputError(f"box faces: {f!r}, allowed x-, x+, y-, y+, z-, z+")
            ax = "xyz".index(f[0])
            i, j = (ax + 1) % 3, (ax + 2) % 3
            corner = lo.copy()
            if f[1] == "+":
                corner[ax] = hi[ax]
            e1 = E[i] * (hi[i] - lo[i])
            e2 = E[j] * (hi[j] - lo[j])
            if f[1] == "+":  # normal e1 x e2 = +axis; swap so it points inwards
                e1, e2 = e2, e1
            out.append(self.add_rectangle(corner, e1, e2, material=material, rotation=rotation, velocity=velocity,
                                          active=active, name=(name or "box") + f))
        return out

    def _add_revolution(self, kind, params, **kw):
        origin, (u, v, a), seg = revolution_segment(kind, params)
        return self._add(kind, REVOLUTION, params, origin, np.stack([u, v, a]), list(seg), **kw)

    def add_cylinder(self, axis_point, axis_dir, radius, z_min, z_max, *, inner=True, phi_range=None, u_dir=None,
                     material=0, rotation=None, velocity=None, active=None, name=None):
        """Finite cylindrical surface of ``radius`` about the axis, for z_min <= z <= z_max measured along
        ``axis_dir`` from ``axis_point`` (m), with its rim edges. ``inner=True``: particles inside (casing);
        ``False``: outside (shaft). Two-sided thin shell. ``phi_range=(φ_from, φ_to)`` (rad, from ``u_dir`` towards
        axis_dir x u_dir) keeps only that sector, with its straight boundary edges (e.g. the casing under the hopper
        opening: φ_to − φ_from = 2π − opening)."""
        p = dict(axis_point=_vec3("cylinder axis_point", axis_point), axis_dir=_unit("cylinder axis_dir", axis_dir),
                 radius=_pos("cylinder radius", radius), z_min=_num("cylinder z_min", z_min),
                 z_max=_num("cylinder z_max", z_max), inner=bool(inner),
                 phi_range=_phi_range("cylinder", phi_range), u_dir=None if u_dir is None else _vec3("u_dir", u_dir))
        if p["z_max"] <= p["z_min"]:
            raise WallInputError(f"cylinder: z_min = {z_min!r}, z_max = {z_max!r}; need z_max > z_min")
        return self._add_revolution("cylinder", p, material=material, rotation=rotation, velocity=velocity,
                                    active=active, name=name)

    def add_cone(self, axis_point, axis_dir, r_min_z, z_min, r_max_z, z_max, *, inner=True, phi_range=None,
                 u_dir=None, material=0, rotation=None, velocity=None, active=None, name=None):
        """Conical frustum surface (hopper): radius ``r_min_z`` at z_min and ``r_max_z`` at z_max along the axis
        (m), rims included; ``inner=True``: particles inside. Two-sided thin shell. ``phi_range``, ``u_dir``: sector
        as in ``add_cylinder``."""
        p = dict(axis_point=_vec3("cone axis_point", axis_point), axis_dir=_unit("cone axis_dir", axis_dir),
                 r_min_z=_pos("cone r_min_z", r_min_z, True), z_min=_num("cone z_min", z_min),
                 r_max_z=_pos("cone r_max_z", r_max_z, True), z_max=_num("cone z_max", z_max), inner=bool(inner),
                 phi_range=_phi_range("cone", phi_range), u_dir=None if u_dir is None else _vec3("u_dir", u_dir))
        if p["z_max"] <= p["z_min"]:
            raise WallInputError(f"cone: z_min = {z_min!r}, z_max = {z_max!r}; need z_max > z_min")
        if p["r_min_z"] == 0 and p["r_max_z"] == 0:
            raise WallInputError("cone: r_min_z = r_max_z = 0; a cone needs a non-zero radius")
        return self._add_revolution("cone", p, material=material, rotation=rotation, velocity=velocity,
                                    active=active, name=name)

    def add_disc(self, center, normal, radius, *, phi_range=None, u_dir=None, material=0, rotation=None,
                 velocity=None, active=None, name=None):
        """Flat two-sided disc of ``radius`` (m) with its rim edge (``phi_range``: a circular sector)."""
        p = dict(center=_vec3("disc center", center), normal=_unit("disc normal", normal),
                 radius=_pos("disc radius", radius), r_inner=0.0, phi_range=_phi_range("disc", phi_range),
                 u_dir=None if u_dir is None else _vec3("u_dir", u_dir))
        return self._add_revolution("disc", p, material=material, rotation=rotation, velocity=velocity,
                                    active=active, name=name)

    def add_annulus(self, center, normal, r_inner, r_outer, *, phi_range=None, u_dir=None, material=0,
                    rotation=None, velocity=None, active=None, name=None):
        """Flat two-sided annulus r_inner <= ρ <= r_outer (m) with both rim edges (``phi_range``: a sector)."""
        p = dict(center=_vec3("annulus center", center), normal=_unit("annulus normal", normal),
                 r_inner=_pos("annulus r_inner", r_inner, True), r_outer=_pos("annulus r_outer", r_outer),
                 phi_range=_phi_range("annulus", phi_range), u_dir=None if u_dir is None else _vec3("u_dir", u_dir))
        if p["r_outer"] <= p["r_inner"]:
            raise WallInputError(f"annulus: r_inner = {r_inner!r}, r_outer = {r_outer!r}; need r_outer > r_inner")
        return self._add_revolution("annulus", p, material=material, rotation=rotation, velocity=velocity,
                                    active=active, name=name)

    def add_roll(self, center, radius, width, *, axis_dir=(1.0, 0.0, 0.0), material=0, rotation=None,
                 velocity=None, active=None, name=None):
        """Solid finite cylinder (press roll) of ``radius`` and ``width`` (m) centred at ``center``, axis along x
        by default; flat ends and rim edges included. Give ``rotation=(center, axis_dir, ω_R)`` to turn it."""
        p = dict(center=_vec3("roll center", center), axis_dir=_unit("roll axis_dir", axis_dir),
                 radius=_pos("roll radius", radius), width=_pos("roll width", width))
        u, v, a = frame_from_axis(p["axis_dir"])
        return self._add("roll", SOLID_CYLINDER, p, p["center"], np.stack([u, v, a]),
                         [p["radius"], 0.5 * p["width"]], material=material, rotation=rotation, velocity=velocity,
                         active=active, name=name)

    def add_helicoid(self, axis_point, axis_dir, pitch, r_inner, r_outer, thickness, z_start, z_end, *,
                     handedness=1, phase=0.0, u_dir=None, material=0, rotation=None, velocity=None, active=None,
                     name=None):
        """Screw flight: a blade from radius ``r_inner`` (shaft) to ``r_outer`` (tip) of axial ``thickness``,
        whose centre helix z_h(ψ) rises by ``pitch`` per turn (m) from z_start (at angle ψ = ``phase`` from
        ``u_dir``, rad) to z_end along ``axis_dir`` from ``axis_point``; ``handedness`` +1 right-handed (z grows
        with the angle about axis_dir), −1 left-handed. Flanks, rim, edges and the radial end faces are exact."""
        p = dict(axis_point=_vec3("helicoid axis_point", axis_point),
                 axis_dir=_unit("helicoid axis_dir", axis_dir), pitch=_pos("helicoid pitch", pitch),
                 r_inner=_pos("helicoid r_inner", r_inner, True), r_outer=_pos("helicoid r_outer", r_outer),
                 thickness=_pos("helicoid thickness", thickness), z_start=_num("helicoid z_start", z_start),
                 z_end=_num("helicoid z_end", z_end), phase=_num("helicoid phase", phase),
                 u_dir=None if u_dir is None else _vec3("helicoid u_dir", u_dir))
        if handedness not in (1, -1):
            raise WallInputError(f"helicoid handedness = {handedness!r}, allowed +1 (right) or -1 (left)")
        p["handedness"] = int(handedness)
        if p["r_outer"] <= p["r_inner"]:
            raise WallInputError(f"helicoid: r_inner = {r_inner!r}, r_outer = {r_outer!r}; need r_outer > r_inner")
        if p["thickness"] >= p["pitch"]:
            raise WallInputError(f"helicoid: thickness = {thickness!r} >= pitch = {pitch!r}; the flight would be "
                                 "solid, need thickness < pitch")
        if p["z_end"] <= p["z_start"]:
            raise WallInputError(f"helicoid: z_start = {z_start!r}, z_end = {z_end!r}; need z_end > z_start")
        u, v, a = frame_from_axis(p["axis_dir"], p["u_dir"])
        lam, ps, pe, zref = helicoid_param(p)
        par = [p["r_inner"], p["r_outer"], 0.5 * p["thickness"], lam, ps, pe, zref]
        return self._add("helicoid", HELICOID, p, p["axis_point"], np.stack([u, v, a]), par, material=material,
                         rotation=rotation, velocity=velocity, active=active, name=name)

    def add_mesh(self, vertices, faces, *, cell_size=None, patch_angle_deg=30.0, material=0, rotation=None,
                 velocity=None, active=None, name=None):
        """Triangle-mesh wall (two-sided) from ``vertices`` (n, 3) m and ``faces`` (m, 3) indices.
        ``cell_size`` (m): grid cell for the triangle search (default: median edge length)."""
        pm = prepare_mesh(vertices, faces, cell_size=cell_size, patch_angle_deg=patch_angle_deg)
        params = dict(n_vertices=int(pm.vertices.shape[0]), n_faces=int(pm.faces.shape[0]))
        return self._add("mesh", MESH, params, np.zeros(3), np.eye(3), [], material=material, rotation=rotation,
                         velocity=velocity, active=active, name=name, mesh=pm)

    def add_stl(self, path, *, scale=1.0, **kw):
        """Triangle-mesh wall read from an STL file with meshio; ``scale`` converts its units to m
        (e.g. 1e-3 for a file in mm). Other keywords as ``add_mesh``."""
        import meshio  # meshio: only for STL files, not with every dem.walls import

        if not os.path.isfile(path):
            raise WallInputError(f"add_stl: path = {path!r} does not exist")
        try:
            msh = meshio.read(path)
        except Exception as exc:  # meshio raises several types
            raise WallInputError(f"add_stl: cannot read {path!r} as STL: {exc}") from None
        tri = [c.data for c in msh.cells if c.type == "triangle"]
        if not tri:
            raise WallInputError(f"add_stl: {path!r} has no triangles")
        return self.add_mesh(np.asarray(msh.points, float) * _pos("add_stl scale", scale), np.concatenate(tri),
                             name=kw.pop("name", os.path.basename(path)), **kw)

    # ---------------------------------------------------------------- export
    def triangulate_wall(self, w, resolution):
        """(vertices, faces) of wall w at t = 0 (meshes as given, analytic shapes via ``triangulate``)."""
        spec = self._walls[w]
        if spec["kind"] == MESH:
            return spec["mesh"].vertices, spec["mesh"].faces
        return triangulate(spec["shape"], spec["params"], resolution)

    def to_stl(self, path, resolution, walls=None, binary=True):
        """Write the chosen walls (default all) at t = 0 as one STL file with meshio (m)."""
        import meshio  # meshio: only for STL files, not with every dem.walls import

        idx = range(len(self)) if walls is None else walls
        V, F, off = [], [], 0
        for w in idx:
            v, f = self.triangulate_wall(w, resolution)
            V.append(v)
            F.append(f + off)
            off += v.shape[0]
        if not V:
            raise WallInputError("to_stl: no walls to export")
        meshio.write(path, meshio.Mesh(np.concatenate(V), [("triangle", np.concatenate(F))]), file_format="stl",
                     binary=binary)

    # ---------------------------------------------------------------- compile
    def _spin(self, spec):
        """(spin_radius, spin_sym) of a wall about its rotation axis."""
        if spec["rotation"] is None:
            return 0.0, 0
        c, k, _, _ = spec["rotation"]
        a = spec["basis"][2]
        on_axis = (abs(abs(a @ k) - 1.0) < 1e-12
                   and np.linalg.norm(np.cross(spec["origin"] - c, k)) < 1e-12 * (1.0 + np.linalg.norm(c)))
        if spec["kind"] == PLANE:
            return math.inf, int(abs(abs(a @ k) - 1.0) < 1e-12)
        full = spec["kind"] != REVOLUTION or spec["par"][6] >= 2 * math.pi
        sym = int(spec["kind"] in (REVOLUTION, SOLID_CYLINDER) and on_axis and full)
        if spec["kind"] == MESH:
            V = spec["mesh"].vertices
            margin = 0.0
        else:
            size = max(float(x) for x in spec["par"][:3]) or 1.0
            res = size / 32.0
            V, _ = triangulate(spec["shape"], spec["params"], res)
            margin = res
        rel = V - c
        dist = np.linalg.norm(rel - np.outer(rel @ k, k), axis=1)
        return float(dist.max() + margin), sym

    def compile(self):
        """Pack the walls into :class:`WallArrays` (flat arrays for the kernels)."""
        nw = len(self._walls)
        if nw == 0:
            raise WallInputError("WallSet.compile: no walls were added")
        kind = np.array([s["kind"] for s in self._walls], np.int64)
        material = np.array([s["material"] for s in self._walls], np.int64)
        origin = np.stack([s["origin"] for s in self._walls])
        basis = np.stack([s["basis"] for s in self._walls])
        par = np.stack([s["par"] for s in self._walls])
        rot_c = np.zeros((nw, 3))
        rot_k = np.zeros((nw, 3))
        sched_t = np.zeros((nw, MAXSEG))
        sched_w = np.zeros((nw, MAXSEG))
        sched_th = np.zeros((nw, MAXSEG))
        sched_n = np.zeros(nw, np.int64)
        spin_radius = np.zeros(nw)
        spin_sym = np.zeros(nw, np.int64)
        for w, s in enumerate(self._walls):
            if s["rotation"] is not None:
                c, k, times, omegas = s["rotation"]
                rot_c[w], rot_k[w] = c, k
                n = times.size
                sched_t[w, :n] = times
                sched_w[w, :n] = omegas
                sched_th[w, 1:n] = np.cumsum(omegas[:-1] * np.diff(times))
                sched_n[w] = n
            spin_radius[w], spin_sym[w] = self._spin(s)
        vel = np.stack([s["velocity"] for s in self._walls])
        active = np.array([s["active"] for s in self._walls], float)
        meshes = [s["mesh"] for s in self._walls if s["kind"] == MESH]
        mesh_id = np.full(nw, -1, np.int64)
        j = 0
        for w, s in enumerate(self._walls):
            if s["kind"] == MESH:
                mesh_id[w] = j
                j += 1
        nm = len(meshes)
        tri_x, tri_v, tri_patch, cell_start, cell_items, cell_far, tri_cell0 = [], [], [], [], [], [], []
        mesh_tri0 = np.zeros(nm, np.int64)
        mesh_ntri = np.zeros(nm, np.int64)
        grid_lo = np.zeros((nm, 3))
        grid_h = np.zeros(nm)
        grid_n = np.zeros((nm, 3), np.int64)
        grid_c0 = np.zeros(nm, np.int64)
        mesh_lo = np.zeros((nm, 3))
        mesh_hi = np.zeros((nm, 3))
        t0 = v0 = c0 = it0 = p0 = 0
        for m, pm in enumerate(meshes):
            ntri = pm.faces.shape[0]
            tri_x.append(pm.vertices[pm.faces])
            tri_v.append(pm.faces + v0)
            tri_patch.append(pm.patch + p0)
            mesh_tri0[m], mesh_ntri[m] = t0, ntri
            grid_lo[m] = pm.lo - pm.h
            grid_h[m] = pm.h
            grid_n[m] = pm.dims
            grid_c0[m] = c0
            mesh_lo[m], mesh_hi[m] = pm.lo, pm.hi
            cell_start.append(pm.cell_start + it0)
            cell_items.append(pm.cell_items + t0)
            cell_far.append(pm.cell_far)
            tri_cell0.append(pm.cell_lo)
            t0 += ntri
            v0 += pm.vertices.shape[0]
            p0 += int(pm.patch.max()) + 1
            c0 += int(np.prod(pm.dims))
            it0 += pm.cell_items.shape[0]
        cat = lambda L, shape, dt: np.concatenate(L).astype(dt) if L else np.zeros(shape, dt)  # noqa: E731
        return WallArrays(kind=kind, material=material, origin=origin, basis=basis, par=par, rot_c=rot_c,
                          rot_k=rot_k, sched_t=sched_t, sched_w=sched_w, sched_th=sched_th, sched_n=sched_n, vel=vel,
                          trans_t0=np.zeros(nw), trans_off=np.zeros((nw, 3)), active=active,
                          spin_radius=spin_radius, spin_sym=spin_sym, mesh_id=mesh_id,
                          tri_x=cat(tri_x, (0, 3, 3), np.float64), tri_v=cat(tri_v, (0, 3), np.int64),
                          tri_patch=cat(tri_patch, (0,), np.int64), mesh_tri0=mesh_tri0, mesh_ntri=mesh_ntri,
                          grid_lo=grid_lo, grid_h=grid_h, grid_n=grid_n, grid_c0=grid_c0,
                          cell_start=cat(cell_start, (0,), np.int64), cell_items=cat(cell_items, (0,), np.int64),
                          cell_far=cat(cell_far, (0,), np.int64), mesh_lo=mesh_lo, mesh_hi=mesh_hi,
                          tri_cell0=cat(tri_cell0, (0, 3), np.int64))
