"""Writer of LIGGGHTS 3.8 input decks from plain parameters (SI units: m, s, kg, Pa).

Contact law written: ``pair_style gran model hertz tangential history [rolling_friction cdt|epsd2]`` and the same
models for every ``fix wall/gran``. LIGGGHTS 3.8 defines (src/normal_model_hertz.h, see docs/dem-contact.md)

    Sn = 2 Y* sqrt(R* δn),  kn = 4/3 Y* sqrt(R* δn),  γn = -2 sqrt(5/6) β sqrt(Sn m*),  β = ln e / sqrt(ln² e + π²)

with Y*, G*, R*, m* the effective pair properties; walls take their material from the wall's atom type. Material
properties go through ``fix property/global`` (youngsModulus, poissonsRatio per atom type; coefficientRestitution,
coefficientFriction, coefficientRollingFriction as per-type-pair matrices). ``hard_particles yes`` is written when
any Young's modulus exceeds 1e9 Pa and ``soft_particles yes`` when any is below 5e6 Pa (LIGGGHTS refuses such
values otherwise).

What LIGGGHTS cannot express is refused with :class:`UnsupportedByLiggghts` (a ValueError) instead of being dropped:
analytic helicoids, cones and finite cylinders as walls (give an STL mesh), restitution outside (0.05, 1], a rolling
model other than cdt/epsd2/none.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Deck", "UnsupportedByLiggghts", "DeckError", "ROLLING_MODELS", "write_stl"]

ROLLING_MODELS = ("none", "cdt", "epsd2")
_WALL_SHAPES_REFUSED = {
    "helicoid": "an analytic helicoid (screw flight) is not a LIGGGHTS primitive: triangulate it to STL and use add_mesh",
    "cone": "an analytic cone is not a LIGGGHTS wall primitive: triangulate it to STL and use add_mesh",
    "disc": "an analytic disc/annulus is not a LIGGGHTS wall primitive: triangulate it to STL and use add_mesh",
    "finite_cylinder": "LIGGGHTS cylinder primitives are infinite: a finite cylinder needs an STL mesh (add_mesh)",
    "roll": "a roll cylinder of finite width needs an STL mesh with move/mesh rotate (add_mesh)",
}


class DeckError(ValueError):
    """Invalid parameter for a LIGGGHTS deck."""


class UnsupportedByLiggghts(DeckError):
    """The requested effect or shape has no LIGGGHTS 3.8 equivalent."""


def _fmt(x) -> str:
    """Shortest exact text of a number (no numpy repr)."""
    return str(int(x)) if isinstance(x, (int, np.integer)) else repr(float(x))


def _matrix(name, value, n_types, lo, hi, lo_open=False):
    m = np.asarray(value, dtype=float)
    if m.ndim == 0:
        m = np.full((n_types, n_types), float(m))
    if m.shape != (n_types, n_types):
        raise DeckError(f"{name} must be a scalar or a {n_types}x{n_types} matrix, got shape {m.shape}")
    if not np.allclose(m, m.T):
        raise DeckError(f"{name} must be symmetric, got {m.tolist()}")
    bad = (m <= lo) if lo_open else (m < lo)
    if np.any(bad | (m > hi)) or not np.all(np.isfinite(m)):
        raise UnsupportedByLiggghts(
            f"{name} = {m.tolist()} outside the range LIGGGHTS accepts ({'(' if lo_open else '['}{lo}, {hi}])"
        )
    return m


@dataclass
class Deck:
    """A LIGGGHTS input deck, built by method calls, written by :meth:`write`.

    Parameters: box_lo, box_hi (m), youngs (Pa, one per atom type), poisson (one per type), restitution, friction,
    rolling_friction (scalars or n_types x n_types matrices), rolling ("none", "cdt", "epsd2"), dt (s),
    gravity (m/s², vector), skin (m), boundary ("f f f" or with "p" for periodic axes), newton off.
    """

    box_lo: tuple
    box_hi: tuple
    youngs: tuple
    poisson: tuple
    restitution: object
    friction: object
    rolling_friction: object = 0.0
    rolling: str = "cdt"
    dt: float = 1e-6
    gravity: tuple = (0.0, 0.0, -9.81)
    skin: float = 2e-4
    boundary: str = "f f f"
    limit_force: bool = False
    thermo_every: int = 1000
    _body: list = field(default_factory=list, init=False, repr=False)
    _meshes: dict = field(default_factory=dict, init=False, repr=False)
    _moves: list = field(default_factory=list, init=False, repr=False)
    _active_moves: dict = field(default_factory=dict, init=False, repr=False)
    _n_move: int = field(default=0, init=False, repr=False)
    _n_ins: int = field(default=0, init=False, repr=False)
    _last_prime: int = field(default=0, init=False, repr=False)
    _files: dict = field(default_factory=dict, init=False, repr=False)
    _n_wall: int = field(default=0, init=False, repr=False)
    _n_templates: int = field(default=0, init=False, repr=False)
    _walls_done: bool = field(default=False, init=False, repr=False)

    def __post_init__(self):
        self.n_types = len(self.youngs)
        if self.n_types < 1 or len(self.poisson) != self.n_types:
            raise DeckError(f"youngs and poisson need one value per atom type, got {self.youngs} and {self.poisson}")
        for y in self.youngs:
            if not (math.isfinite(y) and y > 0):
                raise DeckError(f"youngs = {y} Pa: Young's modulus must be a positive finite number")
        for nu in self.poisson:
            if not (0.0 <= nu < 0.5):
                raise DeckError(f"poisson = {nu}: allowed 0 <= nu < 0.5")
        self.restitution = _matrix("restitution", self.restitution, self.n_types, 0.05, 1.0, lo_open=True)
        self.friction = _matrix("friction", self.friction, self.n_types, 0.0, 1e6)
        if self.rolling not in ROLLING_MODELS:
            raise UnsupportedByLiggghts(f"rolling = {self.rolling!r}: LIGGGHTS deck writer supports {ROLLING_MODELS}")
        self.rolling_friction = _matrix("rolling_friction", self.rolling_friction, self.n_types, 0.0, 1e6)
        lo, hi = np.asarray(self.box_lo, float), np.asarray(self.box_hi, float)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise DeckError(f"box_lo {self.box_lo} / box_hi {self.box_hi}: need 3 values each with hi > lo")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise DeckError(f"dt = {self.dt}: must be a positive finite time step in s")
        if len(self.boundary.split()) != 3 or any(b not in ("f", "p", "m", "s") for b in self.boundary.split()):
            raise DeckError(f"boundary = {self.boundary!r}: three of f, p, m, s expected")

    # ------------------------------------------------------------------ models
    def models(self) -> str:
        """The model string shared by pair_style gran and every fix wall/gran."""
        s = "model hertz tangential history"
        if self.rolling != "none":
            s += f" rolling_friction {self.rolling}"
        if self.limit_force:
            s += " limitForce on"
        return s

    # ------------------------------------------------------------------ walls
    def add_plane(self, axis: str, position: float, wall_type: int) -> str:
        """Infinite plane wall ``fix wall/gran ... primitive type T {x,y,z}plane pos``; returns its fix id (which
        :meth:`remove_fix` can switch off later, e.g. a loading gate)."""
        self._check_type(wall_type, "wall_type")
        if axis not in ("x", "y", "z"):
            raise DeckError(f"axis = {axis!r}: allowed 'x', 'y', 'z'")
        self._n_wall += 1
        self._body.append(
            f"fix wall{self._n_wall} all wall/gran {self.models()} primitive type {wall_type} {axis}plane {_fmt(position)}"
        )
        return f"wall{self._n_wall}"

    def add_box_walls(self, lo, hi, wall_type: int):
        """Six planes bounding [lo, hi] (m)."""
        for d, axis in enumerate("xyz"):
            self.add_plane(axis, lo[d], wall_type)
            self.add_plane(axis, hi[d], wall_type)

    def add_cylinder(self, axis: str, radius: float, center: tuple, wall_type: int):
        """Infinite cylinder wall (particles inside) about ``axis`` through ``center`` (the other two coordinates)."""
        self._check_type(wall_type, "wall_type")
        if axis not in ("x", "y", "z") or not radius > 0 or len(center) != 2:
            raise DeckError(f"cylinder axis={axis!r} radius={radius} center={center}: need x|y|z, radius > 0, 2 coords")
        self._n_wall += 1
        self._body.append(
            f"fix wall{self._n_wall} all wall/gran {self.models()} primitive type {wall_type} "
            f"{axis}cylinder {_fmt(radius)} {_fmt(center[0])} {_fmt(center[1])}"
        )

    def add_analytic_wall(self, shape: str, **_params):
        """Refuses every analytic shape that is not a LIGGGHTS primitive, naming the STL route."""
        if shape in ("plane", "cylinder"):
            raise DeckError(f"use add_plane / add_cylinder for shape {shape!r}")
        msg = _WALL_SHAPES_REFUSED.get(shape, f"wall shape {shape!r} has no LIGGGHTS primitive: use an STL mesh")
        raise UnsupportedByLiggghts(msg)

    def add_mesh(self, name: str, stl_path, wall_type: int, *, group: str = "walls", scale: float = 1.0,
                 rotate: tuple | None = None, linear: tuple | None = None, curvature_deg: float | None = None):
        """Triangle-mesh wall from an STL file (copied next to the deck).

        rotate = (origin (3,), axis (3,), period s): rigid rotation ``fix move/mesh ... rotate`` from step 0
        (right-hand rule about ``axis``, angular speed 2π/period); linear = (vx, vy, vz) m/s translation. Meshes of
        the deck share one ``fix wall/gran ... mesh n_meshes k meshes ...`` (written at the first run; LIGGGHTS 3.8
        refuses a second one), which :meth:`remove_wall_group` can switch off later.
        """
        self._check_type(wall_type, "wall_type")
        if self._walls_done:
            raise DeckError(f"mesh {name!r}: add every mesh before the first run (the wall fixes are written there)")
        if not name.isidentifier() or any(name in g for g in self._meshes.values()):
            raise DeckError(f"mesh name {name!r} must be a new identifier")
        if not group.isidentifier():
            raise DeckError(f"wall group {group!r} must be an identifier")
        if self._meshes and group not in self._meshes:
            raise UnsupportedByLiggghts(
                f"mesh {name!r} in a second wall group {group!r}: LIGGGHTS 3.8 allows one mesh wall fix ('More than "
                "one wall of type mesh is not supported'); put a switchable wall on a primitive (add_plane) instead")
        p = Path(stl_path)
        if not p.is_file():
            raise DeckError(f"stl_path = {os.fspath(p)!r}: file not found")
        fname = f"mesh_{name}.stl"
        self._files[fname] = p
        cmd = f"fix {name} all mesh/surface file {fname} type {wall_type}"
        if scale != 1.0:
            cmd += f" scale {_fmt(scale)}"
        if curvature_deg is not None:
            cmd += f" curvature {_fmt(curvature_deg)}"
        self._body.append(cmd)
        self._meshes.setdefault(group, []).append(name)
        if rotate is not None:
            self.set_rotation(name, *rotate)
        if linear is not None:
            self._moves.append(f"fix lin_{name} all move/mesh mesh {name} linear {' '.join(map(_fmt, linear))}")

    def add_mesh_arrays(self, name: str, vertices, faces, wall_type: int, directory, **kw):
        """Like :meth:`add_mesh` from (vertices (n,3) m, faces (m,3) int); the STL is written into ``directory``
        (pass the deck directory to avoid a copy)."""
        V = np.asarray(vertices, float)
        F = np.asarray(faces, np.int64)
        if V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
            raise DeckError(f"mesh {name!r}: vertices (n, 3) and faces (m, 3) expected, got {V.shape}, {F.shape}")
        if F.min() < 0 or F.max() >= len(V) or not np.all(np.isfinite(V)):
            raise DeckError(f"mesh {name!r}: face indices out of range or non-finite vertices")
        path = Path(directory) / f"mesh_{name}.stl"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_stl(path, V, F, solid=name)
        self.add_mesh(name, path, wall_type, **kw)

    def set_rotation(self, name: str, origin, axis, period: float):
        """Rigid rotation of mesh ``name`` from now on (replaces a previous one; period s > 0, right-hand rule)."""
        if not (period > 0 and math.isfinite(period)) or np.linalg.norm(np.asarray(axis, float)) == 0:
            raise DeckError(f"rotate period = {period} s must be > 0 and axis {axis} non-zero")
        self._n_move += 1
        cmd = (f"fix mv{self._n_move}_{name} all move/mesh mesh {name} rotate origin {' '.join(map(_fmt, origin))} "
               f"axis {' '.join(map(_fmt, axis))} period {_fmt(period)}")
        if self._walls_done:
            self.stop_motion(name)
            self._body.append(cmd)
        else:
            self._moves = [m for m in self._moves if not m.split()[1].endswith(f"_{name}")]
            self._moves.append(cmd)
        self._active_moves[name] = f"mv{self._n_move}_{name}"

    def stop_motion(self, name: str):
        """Stop the rotation of mesh ``name`` (it stays where it is)."""
        fid = self._active_moves.pop(name, None)
        if fid is not None:
            if not self._walls_done:
                self._moves = [m for m in self._moves if m.split()[1] != fid]
            else:
                self._body.append(f"unfix {fid}")

    def remove_wall_group(self, group: str):
        """Switch the walls of ``group`` off from now on (after the first run)."""
        if group not in self._meshes:
            raise DeckError(f"wall group {group!r} unknown; groups: {sorted(self._meshes)}")
        if not self._walls_done:
            raise DeckError("remove_wall_group needs a run before it (the wall fixes are written at the first run)")
        for name in self._meshes[group]:
            self.stop_motion(name)
        self._body.append(f"unfix wg_{group}")

    # ------------------------------------------------------------------ particles
    def add_particles(self, positions, radii, density, atom_type: int = 1, velocities=None, omegas=None):
        """Particles given explicitly (one ``create_atoms single`` per particle is slow; a data file is used).

        positions (n,3) m, radii (n,) m, density scalar or (n,) kg/m³, velocities/omegas (n,3) m/s, rad/s.
        May be called once; LIGGGHTS 3.8 then creates the box from this data file (``read_data`` replaces
        ``create_box``), so the particles exist from step 0.
        """
        self._check_type(atom_type, "atom_type")
        x = np.asarray(positions, float).reshape(-1, 3)
        r = np.asarray(radii, float).reshape(-1)
        n = len(x)
        rho = np.broadcast_to(np.asarray(density, float), (n,))
        v = np.zeros((n, 3)) if velocities is None else np.asarray(velocities, float).reshape(n, 3)
        w = np.zeros((n, 3)) if omegas is None else np.asarray(omegas, float).reshape(n, 3)
        if len(r) != n or n == 0:
            raise DeckError(f"positions ({n}) and radii ({len(r)}) must have the same non-zero length")
        for nm, a in (("positions", x), ("radii", r), ("density", rho), ("velocities", v), ("omegas", w)):
            if not np.all(np.isfinite(a)):
                raise DeckError(f"{nm} contains non-finite values")
        if np.any(r <= 0) or np.any(rho <= 0):
            raise DeckError("radii and density must be > 0")
        lo, hi = np.asarray(self.box_lo), np.asarray(self.box_hi)
        if np.any(x < lo) or np.any(x > hi):
            raise DeckError("a particle position lies outside the simulation box")
        if "particles.data" in self._files:
            raise DeckError("add_particles may be called once per deck")
        lines = ["LIGGGHTS data file written by rollcomp dem.liggghts.deck", "",
                 f"{n} atoms", f"{self.n_types} atom types", ""]
        for d, a in enumerate("xyz"):
            lines.append(f"{_fmt(self.box_lo[d])} {_fmt(self.box_hi[d])} {a}lo {a}hi")
        lines += ["", "Atoms", ""]
        f = _fmt
        lines += [f"{i + 1} {atom_type} {f(2 * r[i])} {f(rho[i])} {f(x[i, 0])} {f(x[i, 1])} {f(x[i, 2])}" for i in range(n)]
        lines += ["", "Velocities", ""]
        lines += [f"{i + 1} {f(v[i, 0])} {f(v[i, 1])} {f(v[i, 2])} {f(w[i, 0])} {f(w[i, 1])} {f(w[i, 2])}" for i in range(n)]
        self._files["particles.data"] = "\n".join(lines) + "\n"

    def add_insertion(self, region_lo, region_hi, *, radii, weights, density, rate: float, n_particles: int,
                      velocity=(0.0, 0.0, 0.0), insert_every: int = 1000, seed: int = 15485863, atom_type: int = 1,
                      all_in: bool = True):
        """Rate-based insertion ``fix insert/rate/region`` in a block region.

        radii (k,) m and number weights (k,) approximate the size distribution (LIGGGHTS 3.8 templates have only
        constant radii); rate particles/s; n_particles total; velocity m/s; seed a prime > 10000; all_in: whole
        spheres inside the region (True) or only their centres (False).
        """
        self._check_type(atom_type, "atom_type")
        radii, weights = np.atleast_1d(radii).astype(float), np.atleast_1d(weights).astype(float)
        if radii.shape != weights.shape or np.any(radii <= 0) or np.any(weights < 0) or weights.sum() <= 0:
            raise DeckError(f"radii {radii} and weights {weights}: same length, radii > 0, weights >= 0, sum > 0")
        if not (rate > 0 and n_particles > 0 and insert_every > 0):
            raise DeckError(f"rate={rate}, n_particles={n_particles}, insert_every={insert_every} must be > 0")
        if seed <= 10000:
            raise DeckError(f"seed = {seed}: LIGGGHTS needs a prime number > 10000")
        names = []
        for r in radii:
            self._n_templates += 1
            nm = f"pts{self._n_templates}"
            names.append(nm)
            self._body.append(
                f"fix {nm} all particletemplate/sphere {self._prime(seed)} atom_type {atom_type} "
                f"density constant {_fmt(density)} radius constant {_fmt(r)}"
            )
        w = weights / weights.sum()
        dist = " ".join(f"{nm} {_fmt(wi)}" for nm, wi in zip(names, w))
        self._n_ins += 1
        k = self._n_ins
        self._body.append(f"fix pdd{k} all particledistribution/discrete/numberbased "
                          f"{self._prime(seed)} {len(names)} {dist}")
        self._body.append(f"region insreg{k} block "
                          + " ".join(f"{_fmt(region_lo[d])} {_fmt(region_hi[d])}" for d in range(3)) + " units box")
        self._body.append(
            f"fix ins{k} all insert/rate/region seed {self._prime(seed)} distributiontemplate pdd{k} "
            f"nparticles {int(n_particles)} particlerate {_fmt(rate)} insert_every {int(insert_every)} "
            f"overlapcheck yes all_in {'yes' if all_in else 'no'} vel constant {' '.join(map(_fmt, velocity))} region insreg{k}"
        )
        return f"ins{k}"

    # ------------------------------------------------------------------ output and run
    def add_dump(self, every: int, columns=("id", "radius", "mass", "x", "y", "z", "vx", "vy", "vz",
                                            "omegax", "omegay", "omegaz"), directory: str = "post"):
        """``dump custom`` every ``every`` steps, one file per frame: post/dump.<step>.txt."""
        if every <= 0:
            raise DeckError(f"dump every = {every}: must be > 0")
        self._body.append(f"shell mkdir {directory}")
        self._body.append(f"dump dmp all custom {int(every)} {directory}/dump.*.txt {' '.join(columns)}")
        fmt = " ".join("%d" if c in ("id", "type") else "%.12g" for c in columns)
        self._body.append(f'dump_modify dmp format "{fmt}" sort id')

    def remove_fix(self, fix_id: str):
        """``unfix`` a fix this deck created (e.g. the id returned by :meth:`add_insertion`)."""
        if f"fix {fix_id} " not in "\n".join(self._body) + "\n":
            raise DeckError(f"fix {fix_id!r} was not created by this deck")
        self._body.append(f"unfix {fix_id}")

    def add_raw(self, command: str):
        """A raw LIGGGHTS command line (variables, fix print, ...), placed at this point of the deck."""
        self._body.append(command)

    def run(self, steps: int, upto: bool = False):
        if steps < 0:
            raise DeckError(f"run steps = {steps}: must be >= 0")
        self._flush_mesh_walls()
        self._body.append(f"run {int(steps)}" + (" upto" if upto else ""))

    # ------------------------------------------------------------------ writing
    def text(self) -> str:
        hard = max(self.youngs) > 1e9
        n = self.n_types
        head = [
            "# LIGGGHTS 3.8 deck written by rollcomp (dem/liggghts/deck.py); SI units",
            "atom_style granular",
            "atom_modify map array",
            f"boundary {self.boundary}",
            "newton off",
            "communicate single vel yes",
            "units si",
        ]
        if hard:
            head.append("hard_particles yes")
        if min(self.youngs) < 5e6:
            head.append("soft_particles yes")
        head += [
        ]
        if "particles.data" in self._files:
            head.append("read_data particles.data")
        else:
            head += ["region domain block " + " ".join(f"{_fmt(self.box_lo[d])} {_fmt(self.box_hi[d])}" for d in range(3))
                     + " units box", f"create_box {n} domain"]
        head += [
            f"neighbor {_fmt(self.skin)} bin",
            "neigh_modify delay 0",
            "fix m1 all property/global youngsModulus peratomtype " + " ".join(map(_fmt, self.youngs)),
            "fix m2 all property/global poissonsRatio peratomtype " + " ".join(map(_fmt, self.poisson)),
            f"fix m3 all property/global coefficientRestitution peratomtypepair {n} "
            + " ".join(map(_fmt, self.restitution.ravel())),
            f"fix m4 all property/global coefficientFriction peratomtypepair {n} " + " ".join(map(_fmt, self.friction.ravel())),
        ]
        if self.rolling != "none":
            head.append(f"fix m5 all property/global coefficientRollingFriction peratomtypepair {n} "
                        + " ".join(map(_fmt, self.rolling_friction.ravel())))
        head += [
            f"pair_style gran {self.models()}",
            "pair_coeff * *",
            f"timestep {_fmt(self.dt)}",
            "fix integr all nve/sphere",
        ]
        g = np.asarray(self.gravity, float)
        gm = float(np.linalg.norm(g))
        if gm > 0:
            head.append(f"fix gravi all gravity {_fmt(gm)} vector {' '.join(_fmt(c / gm) for c in g)}")
        head += [
            "thermo_style custom step atoms ke cpu",
            f"thermo {int(self.thermo_every)}",
            "thermo_modify lost ignore norm no",
        ]
        return "\n".join(head + self._body) + "\n"

    def write(self, directory, name: str = "in.deck") -> Path:
        """Write the deck, its data file and meshes into ``directory``; returns the deck path."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        for fname, src in self._files.items():
            if isinstance(src, Path):
                if not (d / fname).exists() or not os.path.samefile(src, d / fname):
                    shutil.copyfile(src, d / fname)
            else:
                (d / fname).write_text(src)
        path = d / name
        path.write_text(self.text())
        return path

    # ------------------------------------------------------------------ helpers
    def _prime(self, seed: int) -> int:
        """A prime >= seed not used before in this deck (LIGGGHTS wants distinct seeds for every random fix)."""
        p = _next_prime(max(int(seed), self._last_prime + 1))
        self._last_prime = p
        return p

    def _check_type(self, t, what):
        if not (isinstance(t, (int, np.integer)) and 1 <= t <= self.n_types):
            raise DeckError(f"{what} = {t}: atom types are 1..{self.n_types}")

    def _flush_mesh_walls(self):
        if self._meshes and not self._walls_done:
            for group, names in self._meshes.items():
                self._body.append(f"fix wg_{group} all wall/gran {self.models()} mesh n_meshes {len(names)} "
                                  f"meshes {' '.join(names)}")
            self._body += self._moves  # LIGGGHTS 3.8: move/mesh only after the wall fix that uses the mesh
            self._walls_done = True


def write_stl(path, vertices, faces, solid: str = "rollcomp"):
    """ASCII STL of a triangle mesh (m); facet normals from the vertex order (right-hand rule)."""
    V = np.asarray(vertices, float)
    F = np.asarray(faces, np.int64)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    out = [f"solid {solid}"]
    for k in range(len(F)):
        out.append("facet normal " + " ".join(repr(float(x)) for x in n[k]))
        out.append("outer loop")
        for p in (a[k], b[k], c[k]):
            out.append("vertex " + " ".join(repr(float(x)) for x in p))
        out.append("endloop")
        out.append("endfacet")
    out.append(f"endsolid {solid}")
    Path(path).write_text("\n".join(out) + "\n")
    return Path(path)


def _next_prime(n: int) -> int:
    n = max(int(n), 10007)
    while True:
        if n % 2 and all(n % k for k in range(3, int(n ** 0.5) + 1, 2)):
            return n
        n += 1
