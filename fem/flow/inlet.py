"""Inlet condition of the nip flow, its quadrature and its flux (docs/fem-flow.md, "Inlet").

``axial`` (the scenes'): u_z = u_in,z(x, y, t) on the inlet nodes, u_x and u_y free (thesis fig. 3.12 assigns the
axial CG velocity to the inlet nodes); ``all``: u = u_in, its wall-normal component removed on the inlet edge nodes.
Either way the nodal field is scaled so that its discrete flux Σ_i w_i u_z,i (w_i = ∫_in φ_i dA) is the callable's own
Q = ∫_in u_z dA, taken by a quadrature independent of the mesh (:func:`inlet_quadrature`).
Feed check: ρ_in Q < ρ_ceiling δ_min w_R ω_R R, the most the gap passes.  Units: m, m/s, m³/s.
"""
from __future__ import annotations

import numpy as np

__all__ = ["Inlet", "inlet_quadrature", "check_feed", "InletOverfeedError", "InletError"]


class InletError(RuntimeError):
    """The inlet field or facets cannot be used (non-finite values, unsupported facets)."""


class InletOverfeedError(ValueError):
    """The inlet mass flow cannot leave through the gap below full density."""


def inlet_quadrature(facet_xyz, width: float, height: float, cells_across: int = 48):
    """Points (m, 3) and weights (m,) [m²] of a tensor 2 × 2 Gauss rule on sub-cells of the inlet facets.

    ``facet_xyz`` (n_f, k, 3): the facets' geometry nodes in dolfinx order (k = 4: quadrilateral, bilinear map
    x(s, t) = (1−s)(1−t) x_0 + s(1−t) x_1 + (1−s)t x_2 + s t x_3; k = 3: triangle through the Duffy map
    (ξ, η) = (s, t(1−s))).  Each facet is cut into ⌈e_s / δ⌉ × ⌈e_t / δ⌉ sub-cells, e_s, e_t its edge lengths
    along s and t and δ = min(width, height) / cells_across, so that the rule resolves a field given on a grid of
    spacing ≳ δ (the CG grid) whatever the FEM mesh.
    ∫ u dA ≈ Σ_q w_q u(x_q); exact for a bilinear u on quadrilaterals and a linear u on triangles."""
    X = np.asarray(facet_xyz, float)
    if X.size == 0:
        return np.zeros((0, 3)), np.zeros(0)
    k = X.shape[1]
    if k not in (3, 4):
        raise InletError(f"inlet facets with {k} geometry nodes: only affine quadrilaterals (4) and "
                         "triangles (3) are supported")
    delta = min(width, height) / cells_across
    # sub-cells along s (edge x_0 → x_1) and t (x_0 → x_2; the longer of the opposite pair on quadrilaterals)
    e_s = np.linalg.norm(X[:, 1] - X[:, 0], axis=1)
    e_t = np.linalg.norm(X[:, 2] - X[:, 0], axis=1)
    if k == 4:
        e_s = np.maximum(e_s, np.linalg.norm(X[:, 3] - X[:, 2], axis=1))
        e_t = np.maximum(e_t, np.linalg.norm(X[:, 3] - X[:, 1], axis=1))
    else:   # the Duffy map stretches along s and t alike: use the longest edge for both
        e_s = e_t = np.maximum(np.maximum(e_s, e_t), np.linalg.norm(X[:, 2] - X[:, 1], axis=1))
    m_s = np.maximum(1, np.ceil(e_s / delta).astype(int))
    m_t = np.maximum(1, np.ceil(e_t / delta).astype(int))
    pts, wts = [], []
    g = 0.5 / np.sqrt(3.0)
    for ms, mt in np.unique(np.column_stack([m_s, m_t]), axis=0):
        sel = np.flatnonzero((m_s == ms) & (m_t == mt))
        cs, ct = (np.arange(ms) + 0.5) / ms, (np.arange(mt) + 0.5) / mt
        s, t = (a.ravel() for a in np.meshgrid(np.concatenate([cs - g / ms, cs + g / ms]),
                                               np.concatenate([ct - g / mt, ct + g / mt]), indexing="ij"))
        w_ref = np.full(s.size, 1.0 / s.size)
        Xs = X[sel]
        if k == 4:
            N = np.column_stack([(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, s * t])
            dNs = np.column_stack([-(1 - t), 1 - t, -t, t])
            dNt = np.column_stack([-(1 - s), -s, 1 - s, s])
        else:
            xi, eta = s, t * (1 - s)
            N = np.column_stack([1 - xi - eta, xi, eta])
            w_ref = w_ref * (1 - s)
            dNs = np.tile([-1.0, 1.0, 0.0], (s.size, 1))
            dNt = np.tile([-1.0, 0.0, 1.0], (s.size, 1))
        x = np.einsum("qa,fad->fqd", N, Xs)
        J = np.linalg.norm(np.cross(np.einsum("qa,fad->fqd", dNs, Xs), np.einsum("qa,fad->fqd", dNt, Xs)), axis=2)
        pts.append(x.reshape(-1, 3))
        wts.append((J * w_ref[None, :]).ravel())
    return np.concatenate(pts), np.concatenate(wts)


def wall_normals(xyz, geo):
    """Unit normals of the walls an inlet node lies on: list of (index array, normals (k, 3))."""
    tol = 1e-9 + 1e-6 * geo.gap
    out = []
    for sgn in (-1.0, 1.0):
        i = np.flatnonzero(np.abs(xyz[:, 0] - sgn * 0.5 * geo.w_roll) < tol)
        out.append((i, np.tile([sgn, 0.0, 0.0], (len(i), 1))))
        hy = float(geo.half_height(geo.z_in))
        i = np.flatnonzero(np.abs(xyz[:, 1] - sgn * hy) < tol)
        if geo.z_meet > geo.z_in + 1e-12:       # chamber wall
            n = np.tile([0.0, sgn, 0.0], (len(i), 1))
        else:                                   # roll surface
            r = np.column_stack([0 * i, sgn * geo.y_axis - xyz[i, 1], geo.z_gap - xyz[i, 2]])
            n = r / np.linalg.norm(r, axis=1)[:, None]
        out.append((i, n))
    return out


class Inlet:
    """The inlet Dirichlet condition of the velocity space V on the facets tagged ``tag``; ``field(points (n, 3), t)
    -> (n, 3)`` is the inlet velocity [m/s].  :meth:`set` puts the field of time t into the condition ``bc``."""

    def __init__(self, V, facet_tags, tag: int, geo, components: str, field, ds):
        import dolfinx
        import dolfinx.fem.petsc  # noqa: F401
        import ufl
        from petsc4py import PETSc

        mesh = V.mesh
        self.field, self.components, self.comm = field, components, mesh.comm
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        facets = facet_tags.find(tag)
        self.dofs = dolfinx.fem.locate_dofs_topological(V, fdim, facets)
        self.xyz = V.tabulate_dof_coordinates()[self.dofs]
        self.wall_normals = wall_normals(self.xyz, geo)
        self.u_in = dolfinx.fem.Function(V)
        # flux weights w_i = ∫_in φ_i dA of the z components of the owned inlet dofs (the inlet is the plane z = z_in)
        wf = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(
            ufl.TestFunction(V)[2] * ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags)(tag)))
        wf.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._own = self.dofs < V.dofmap.index_map.size_local
        self._wz = wf.array_r.reshape(-1, 3)[self.dofs[self._own], 2].copy()
        wf.destroy()
        own_f = facets[facets < mesh.topology.index_map(fdim).size_local]
        nodes = dolfinx.mesh.entities_to_geometry(mesh, fdim, own_f, False)
        self._qx, self._qw = inlet_quadrature(mesh.geometry.x[nodes], geo.w_roll,
                                              2.0 * float(geo.half_height(geo.z_in)))
        if components == "axial":
            V_z, _ = V.sub(2).collapse()
            self.u_in_z = dolfinx.fem.Function(V_z)
            dz = dolfinx.fem.locate_dofs_topological((V.sub(2), V_z), fdim, facets)
            # the collapsed dof of each inlet block dof's z component (same nodes, same order as dofs)
            inv = np.full(V.dofmap.index_map_bs * (V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts),
                          -1, dtype=np.int64)
            inv[np.asarray(dz[0])] = np.asarray(dz[1])
            self._zdofs = inv[3 * np.asarray(self.dofs, dtype=np.int64) + 2]
            if np.any(self._zdofs < 0):
                raise InletError("inlet: z dofs of the collapsed space do not match the inlet nodes")
            self.bc = dolfinx.fem.dirichletbc(self.u_in_z, dz, V.sub(2))
        else:
            self.bc = dolfinx.fem.dirichletbc(self.u_in, self.dofs)
        self._rate_form = dolfinx.fem.form(ufl.dot(self.u_in, ufl.as_vector((0.0, 0.0, 1.0))) * ds(tag))
        self.flux_nodal = self.flux_prescribed = float("nan")

    def _flux(self, vals) -> float:
        """Σ_i w_i u_z,i over all ranks [m³/s]."""
        return self.comm.allreduce(float(np.dot(self._wz, vals[self._own, 2])))

    def set(self, t: float):
        """The condition of time t: the nodal field, without its wall-normal part under ``all``, scaled to Q(t)."""
        vals = np.asarray(self.field(self.xyz, t), float).reshape(-1, 3).copy()
        if not np.all(np.isfinite(vals)):
            raise InletError(f"inlet velocity at t = {t:.6g} s contains non-finite values")
        q_nodal = self._flux(vals)
        q_cb = self.comm.allreduce(float(np.dot(
            self._qw, np.asarray(self.field(self._qx, t), float).reshape(-1, 3)[:, 2])))
        q0 = q_cb if q_cb > 0 else q_nodal
        if self.components == "axial":
            vals[:, :2] = 0.0       # not prescribed: the wall penalty sets u·n = 0 through the free u_x, u_y
        else:                       # the inlet nodes on a wall move along it (u·n = 0 there)
            for i, n in self.wall_normals:
                vals[i] -= np.sum(vals[i] * n, axis=1)[:, None] * n
        q1 = self._flux(vals)
        if q0 > 0 and q1 > 0:
            vals *= q0 / q1
        self.flux_nodal, self.flux_prescribed = q_nodal, q0
        self.u_in.x.array.reshape(-1, 3)[self.dofs] = vals
        self.u_in.x.scatter_forward()
        if self.components == "axial":
            self.u_in_z.x.array[self._zdofs] = vals[:, 2]
            self.u_in_z.x.scatter_forward()

    def rate(self, t: float) -> float:
        """Q = ∫_in u_z dA of the condition at time t [m³/s] (the powder's volume rate at ρ_in)."""
        import dolfinx
        self.set(t)
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(self._rate_form))

    def mean_velocity(self):
        """The mean prescribed velocity over the inlet nodes of all ranks (the first solve's start)."""
        loc = self.u_in.x.array.reshape(-1, 3)[self.dofs].mean(axis=0) if len(self.dofs) else np.zeros(3)
        return self.comm.allreduce(loc * len(self.dofs)) / max(self.comm.allreduce(len(self.dofs)), 1)


def check_feed(flow, times) -> dict:
    """Raise :class:`InletOverfeedError` if the mean inlet mass flow ρ_in Q exceeds ρ_ceiling δ_min w_R ω_R R;
    returns the mean volume rate Q, the ribbon density it makes and the nodal flux over Q (1: the mesh resolves
    the inlet field)."""
    s, g = flow.s, flow.geo
    q_t, nod_t = [], []
    for t in times:
        q_t.append(flow.inlet.rate(t))
        nod_t.append(flow.inlet.flux_nodal)
    q = float(np.mean(q_t))
    nodal = float(np.mean(nod_t))
    qmax = s.density_ceiling * g.gap * g.w_roll * flow.v_roll
    rho_gap = s.inlet_density * q / (g.gap * g.w_roll * flow.v_roll)
    if q * s.inlet_density >= qmax:
        raise InletOverfeedError(
            f"inlet feed {q:.4g} m^3/s at relative density {s.inlet_density} needs a ribbon density of {rho_gap:.3f} "
            f"at the roll speed {flow.v_roll:.4g} m/s through the gap {g.gap} m x {g.w_roll} m, "
            f"above the allowed ceiling {s.density_ceiling}: lower the inlet velocity or raise the roll speed")
    if q <= 0:
        raise InletOverfeedError(f"inlet volume rate {q:.4g} m^3/s must be positive (flow along +z)")
    return {"inlet_volume_rate": q, "ribbon_density_estimate": rho_gap,
            "inlet_nodal_flux_ratio": nodal / q if q else float("nan")}
