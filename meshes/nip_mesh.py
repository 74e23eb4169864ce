"""gmsh generator of the 3-D powder domain of a roll compactor, from the inlet plane to the minimum gap.

Geometry (SI units, axes as in the project: z along the flow, y the gap normal, x across the roll width):

* two rigid rolls of radius R = d_R/2 with axes along x at (y, z) = (±(g/2 + R), z_gap), g the minimum gap;
  the roll surfaces are y = ±(g/2 + R − sqrt(R² − (z_gap − z)²));
* a chamber of half-height H = w_chamber/2 (walls y = ±H) from the inlet plane z_in to the point z_meet where the
  roll surface reaches the wall, z_meet = z_gap − sqrt(R² − (g/2 + R − H)²) (the B050H numbers: z_meet = 16.46 cm,
  the scene's z2 = 16.5 cm);
* cheek plates (side seals) at x = ±w_R/2 over the whole length: the FEM domain is the powder between the rolls over
  the seal width.  The 6 cm wide chamber is cut to the 3.8 cm seal width at the inlet plane (our reading of the
  thesis, whose FEM inlet is 61 × 20 nodes over the roll width; documented in docs/fem-flow.md).
* outlet: the plane z = z_gap (minimum gap).

The profile in the (y, z) plane is a structured quadrilateral (transfinite) with n_y divisions across the gap and n_z
along the flow (graded towards the gap), extruded over the width in n_x layers: hexahedra, or tetrahedra (each hex
split) if ``cell="tetrahedron"``.  No symmetry is assumed.

Facet tags (``TAGS``): inlet, upper_roll, lower_roll, left_seal (x = −w_R/2), right_seal (x = +w_R/2),
chamber_walls, outlet.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["NipGeometry", "NipMeshParams", "TAGS", "build_nip_mesh", "roll_surface_y", "mesh_from_params"]

TAGS = {"inlet": 1, "upper_roll": 2, "lower_roll": 3, "left_seal": 4, "right_seal": 5, "chamber_walls": 6,
        "outlet": 7}


class NipMeshError(ValueError):
    """A geometry or mesh parameter is outside its allowed range."""


@dataclass(frozen=True)
class NipGeometry:
    """Roll-compactor geometry [m]; defaults are the Komarek B050H values of the thesis (Table 3.1, 3.3)."""
    d_roll: float = 0.10          # roll diameter d_R
    w_roll: float = 0.038         # roll (and seal) width w_R
    gap: float = 0.002            # minimum gap δ_min
    w_chamber: float = 0.06       # chamber side w (square section)
    z_in: float = 0.15            # inlet plane (the CG plane z1)
    z_gap: float = 0.21           # minimum gap (z4)

    def __post_init__(self):
        for name in ("d_roll", "w_roll", "gap", "w_chamber"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise NipMeshError(f"NipGeometry.{name} = {v!r}: must be a positive length in m")
        if not self.gap < self.w_chamber:
            raise NipMeshError(f"NipGeometry.gap = {self.gap} must be smaller than w_chamber = {self.w_chamber}")
        if not (self.z_gap - self.z_in) > 0:
            raise NipMeshError(f"NipGeometry.z_in = {self.z_in} must lie upstream of z_gap = {self.z_gap}")
        if not 0.5 * self.w_chamber < self.y_axis:
            raise NipMeshError(f"NipGeometry.w_chamber = {self.w_chamber}: the chamber half-height must be below the "
                               f"roll axis height gap/2 + d_roll/2 = {self.y_axis} m so that the rolls close it")

    @property
    def radius(self) -> float:
        return 0.5 * self.d_roll

    @property
    def y_axis(self) -> float:
        """|y| of the roll axes."""
        return 0.5 * self.gap + self.radius

    @property
    def z_meet(self) -> float:
        """Where the roll surface reaches the chamber wall y = ±w_chamber/2 (or z_in if the rolls start earlier)."""
        h = 0.5 * self.w_chamber
        c = self.y_axis - h
        if c <= 0:
            return self.z_in
        zm = self.z_gap - math.sqrt(max(self.radius ** 2 - c ** 2, 0.0))
        return max(zm, self.z_in)

    def half_height(self, z):
        """Half-height of the powder domain at z: min(chamber wall, roll surface)."""
        return np.minimum(0.5 * self.w_chamber, roll_surface_y(self, z))

    def roll_axis(self, side: int) -> np.ndarray:
        """(x, y, z) of a point on the axis of the upper (side=+1) or lower (side=-1) roll."""
        return np.array([0.0, side * self.y_axis, self.z_gap])

    def area(self, z) -> float:
        """Cross-section area of the domain at z [m²]."""
        return 2.0 * self.half_height(z) * self.w_roll


def roll_surface_y(geo: NipGeometry, z):
    """|y| of the roll surface at axial position z (z ≤ z_gap)."""
    s = np.clip(geo.z_gap - np.asarray(z, float), 0.0, geo.radius)
    return geo.y_axis - np.sqrt(geo.radius ** 2 - s ** 2)


@dataclass(frozen=True)
class NipMeshParams:
    """Mesh resolution: divisions along the flow (n_z), across the gap (n_y) and across the width (n_x).

    ``refine`` multiplies all three; ``grading`` < 1 makes the z-divisions shrink geometrically towards the gap
    (ratio of the last to the first cell length = grading**(n_z - 1) is not used; gmsh 'Progression' coefficient)."""
    n_z: int = 12
    n_y: int = 4
    n_x: int = 6
    refine: float = 1.0
    grading: float = 0.9
    cell: str = "hexahedron"

    def __post_init__(self):
        for name in ("n_z", "n_y", "n_x"):
            v = getattr(self, name)
            if int(v) != v or v < 1:
                raise NipMeshError(f"NipMeshParams.{name} = {v!r}: must be a positive integer")
        if not (np.isfinite(self.refine) and self.refine > 0):
            raise NipMeshError(f"NipMeshParams.refine = {self.refine!r}: must be > 0")
        if not (0.5 <= self.grading <= 1.0):
            raise NipMeshError(f"NipMeshParams.grading = {self.grading!r}: allowed 0.5 ... 1.0")
        if self.cell not in ("hexahedron", "tetrahedron"):
            raise NipMeshError(f"NipMeshParams.cell = {self.cell!r}: allowed 'hexahedron', 'tetrahedron'")

    def counts(self) -> tuple[int, int, int]:
        r = self.refine
        return (max(1, round(self.n_z * r)), max(1, round(self.n_y * r)), max(1, round(self.n_x * r)))


def _build_gmsh_model(gmsh, geo: NipGeometry, mp: NipMeshParams):
    nz, ny, nx = mp.counts()
    m = gmsh.model
    m.add("nip")
    x0 = -0.5 * geo.w_roll
    H = 0.5 * geo.w_chamber
    zm = geo.z_meet
    h_in = float(geo.half_height(geo.z_in))
    p = m.geo.addPoint
    # points in the plane x = x0 (profile in y, z)
    pi_u, pi_l = p(x0, h_in, geo.z_in), p(x0, -h_in, geo.z_in)
    po_u, po_l = p(x0, 0.5 * geo.gap, geo.z_gap), p(x0, -0.5 * geo.gap, geo.z_gap)
    cu, cl = p(x0, geo.y_axis, geo.z_gap), p(x0, -geo.y_axis, geo.z_gap)
    has_chamber = zm > geo.z_in + 1e-12
    # split the z divisions between chamber and roll section proportionally to their length
    L = geo.z_gap - geo.z_in
    nz_ch = int(round(nz * (zm - geo.z_in) / L)) if has_chamber else 0
    if has_chamber:
        nz_ch = min(max(nz_ch, 1), nz - 1) if nz > 1 else 0
        if nz_ch == 0:
            raise NipMeshError(f"NipMeshParams.n_z = {nz}: needs at least 2 divisions when the domain has a chamber "
                               "section and a roll section")
    nz_roll = nz - nz_ch
    line, arc = m.geo.addLine, m.geo.addCircleArc
    c_in = line(pi_l, pi_u)
    c_out = line(po_u, po_l)
    if has_chamber:
        pm_u, pm_l = p(x0, H, zm), p(x0, -H, zm)
        w_u, w_l = line(pi_u, pm_u), line(pm_l, pi_l)
        a_u, a_l = arc(pm_u, cu, po_u), arc(po_l, cl, pm_l)
        loop = [c_in, w_u, a_u, c_out, a_l, w_l]
    else:
        a_u, a_l = arc(pi_u, cu, po_u), arc(po_l, cl, pi_l)
        loop = [c_in, a_u, c_out, a_l]
    cl_tag = m.geo.addCurveLoop(loop)
    s = m.geo.addPlaneSurface([cl_tag])
    m.geo.mesh.setTransfiniteCurve(c_in, ny + 1)
    m.geo.mesh.setTransfiniteCurve(c_out, ny + 1)
    g = mp.grading
    if has_chamber:
        m.geo.mesh.setTransfiniteCurve(w_u, nz_ch + 1)
        m.geo.mesh.setTransfiniteCurve(w_l, nz_ch + 1)
        m.geo.mesh.setTransfiniteCurve(a_u, nz_roll + 1, "Progression", g)
        m.geo.mesh.setTransfiniteCurve(a_l, nz_roll + 1, "Progression", 1.0 / g)
        corners = [pi_l, pi_u, po_u, po_l]
    else:
        m.geo.mesh.setTransfiniteCurve(a_u, nz_roll + 1, "Progression", g)
        m.geo.mesh.setTransfiniteCurve(a_l, nz_roll + 1, "Progression", 1.0 / g)
        corners = [pi_l, pi_u, po_u, po_l]
    m.geo.mesh.setTransfiniteSurface(s, "Left", corners)
    recombine = mp.cell == "hexahedron"
    if recombine:
        m.geo.mesh.setRecombine(2, s)
    ext = m.geo.extrude([(2, s)], geo.w_roll, 0, 0, numElements=[nx], recombine=recombine)
    m.geo.synchronize()
    # ext: [top surface, volume, lateral surfaces in the order of the loop curves]
    top, vol = ext[0], ext[1]
    lateral = [e[1] for e in ext[2:]]
    lat = dict(zip(loop, lateral))
    groups = {"inlet": [lat[c_in]], "outlet": [lat[c_out]], "upper_roll": [lat[a_u]], "lower_roll": [lat[a_l]],
              "left_seal": [s], "right_seal": [top[1]],
              "chamber_walls": [lat[w_u], lat[w_l]] if has_chamber else []}
    for name, tags in groups.items():
        if tags:
            m.addPhysicalGroup(2, tags, TAGS[name], name=name)
    m.addPhysicalGroup(3, [vol[1]], 1, name="powder")
    if not recombine:
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)
    m.mesh.generate(3)


def build_nip_mesh(geo: NipGeometry | None = None, mesh_params: NipMeshParams | None = None, comm=None):
    """Generate the mesh with gmsh on rank 0 and distribute it: returns (mesh, facet_tags) of dolfinx."""
    import dolfinx_solver  # noqa: F401  (must precede dolfinx / petsc4py)
    import gmsh  # gmsh, dolfinx, mpi4py: the FEM's heavy dependencies, only where a mesh is built
    from dolfinx.io import gmsh as dgmsh  # dolfinx
    from mpi4py import MPI  # mpi4py

    geo = geo or NipGeometry()
    mp = mesh_params or NipMeshParams()
    comm = comm or MPI.COMM_WORLD
    init_here = not gmsh.isInitialized()
    if init_here:
        gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if comm.rank == 0:
            _build_gmsh_model(gmsh, geo, mp)
        data = dgmsh.model_to_mesh(gmsh.model, comm, 0, gdim=3)
    finally:
        if comm.rank == 0:
            gmsh.model.remove()
        if init_here:
            gmsh.finalize()
    return data.mesh, data.facet_tags


def mesh_from_params(geo: NipGeometry, mesh_params: NipMeshParams, **changes):
    """Convenience: build a mesh with some mesh parameters changed (e.g. refine=2)."""
    return build_nip_mesh(geo, replace(mesh_params, **changes))
