"""Eulerian rigid-viscoplastic flow of the powder through the fixed nip mesh (velocity u, relative density ρ).

Momentum (quasi-static, inertia neglected), weak form for all v with v = 0 on the inlet:

    ∫ σ(u, ρ) : ∇v dx + Σ_walls ∫ [ κ (u·n)(v·n) + μ p_n s·v / sqrt(|s|² + v_0²) ] ds = 0,
    s = (I − n⊗n)(u − v_w),  p_n = max(−n·σ(u_lag)·n, 0)  (lagged),  κ = γ B / (ε̇_ref h)

with σ from stress.py (DPC cap, associated flow, regularised by ε̇_0 and c_v), n the exact analytic normal of each
wall (roll cylinders, seal and chamber planes), v_w = ω × (x − x_axis) on the rolls and 0 on seals and walls.
Inlet: u_z = u_in,z(x, y, t) with u_x, u_y free (``inlet_components="axial"``, the scenes' default: thesis fig. 3.12
assigns the axial CG velocity to the inlet nodes), or u = u_in (``"all"``: the three components, the normal component
of a wall removed on the inlet edge nodes); either way the field is rescaled so that its discrete flux is the inlet
callable's own ∫ u_z dA over the inlet section, from a mesh-independent quadrature, ``inlet_quadrature``;
outlet (minimum gap): u_z = ω_R R, u_y = 0, u_x traction free ("ribbon_speed", default) or traction free.

Mass (BDF2 or backward Euler, SUPG, conservative form integrated by parts so that the walls carry no mass flux):
    ∫ [δρ w − ρ u*·∇w] dx + ∫_out ρ u*·n w ds + ∫_in ρ_in u*·n w ds
        + ∫ τ (u*·∇w) [δρ + ∇·(ρu*)] dx = 0      (inflow ρ = ρ_in imposed weakly, upwind),
δρ = (a0 ρ + a1 ρ_n + a2 ρ_{n−1})/Δt (time_scheme.py: variable-step BDF2, ``time_scheme="bdf2"``; a0 = 1, a1 = −1,
a2 = 0 for backward Euler, the first step and a step without history), u* = u_n the lagged velocity (with
``velocity_extrapolation`` under BDF2 u* = u_n + ω (u_n − u_{n−1}), ω = Δt/Δt_prev, extrapolated to the new
time: off, it is unstable at T_S/24 on the quick verification mesh),
τ = ((2/Δt)² + (2|u*|/h)²)^(-1/2).  The mass above ρ_ceiling then moves to the neighbouring nodes (ceiling.py,
``ceiling_mode="conserve"``, reported), and what is still outside [ρ_floor, ρ_ceiling] is clipped (counted and
reported, with the mass the clip removes: the clip is the only mass sink of the discrete scheme,
d/dt∫ρ = in − out − clipped).
Units: SI (m, s, Pa); ρ is the relative density (−).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from fem.dpc import DPCTable, dpc_parameters, stress_ufl

from .settings import FlowSettings
from .time_scheme import EULER, bdf2_coefficients, extrapolation_factor

__all__ = ["NipFlow", "inlet_quadrature", "FlowSolverError", "InletOverfeedError", "StepReport"]

log = logging.getLogger("rollcomp.fem.flow")


class FlowSolverError(RuntimeError):
    """The flow solve failed (non-finite values, Newton failure after all step cuts)."""


class InletOverfeedError(ValueError):
    """The inlet mass flow cannot leave through the gap below full density."""


@dataclass
class StepReport:
    t: float
    dt: float
    newton_its: int
    passes: int
    cuts: int
    clipped_low: int
    clipped_high: int
    rho_min: float
    rho_max: float
    messages: list = field(default_factory=list)
    clipped_mass: float = 0.0      # ∫(ρ − clip(ρ)) dx removed by the clip in this step (m³ × relative density)
    moved_mass: float = 0.0        # mass above the ceiling moved to neighbouring nodes (ceiling_mode "conserve")


_SNES_REASONS = {-1: "function domain error", -2: "function count exceeded", -3: "linear solve failed",
                 -4: "residual norm is NaN/inf", -5: "maximum iterations reached", -6: "line search failed",
                 -7: "inner solve failed", -8: "diverged (dtol)", -9: "Jacobian domain error", -10: "trust region"}


def inlet_quadrature(facet_xyz, width: float, height: float, cells_across: int = 48):
    """Points (m, 3) and weights (m,) [m²] of a tensor 2 × 2 Gauss rule on sub-cells of the inlet facets.

    ``facet_xyz`` (n_f, k, 3): the facets' geometry nodes in dolfinx order (k = 4: quadrilateral, bilinear map
    x(s, t) = (1−s)(1−t) x_0 + s(1−t) x_1 + (1−s)t x_2 + s t x_3; k = 3: triangle through the Duffy map
    (ξ, η) = (s, t(1−s))).  Each facet is cut into ⌈e_s / δ⌉ × ⌈e_t / δ⌉ sub-cells, e_s, e_t its edge lengths
    along s and t and δ = min(width, height) / cells_across, so that the rule resolves a field given on a grid of spacing ≳ δ
    (the CG grid, Δ/2 = 1.1–1.9 mm against δ = 0.8 mm on the quick scene) whatever the FEM mesh.
    ∫ u dA ≈ Σ_q w_q u(x_q); exact for a bilinear u on quadrilaterals and a linear u on triangles."""
    X = np.asarray(facet_xyz, float)
    if X.size == 0:
        return np.zeros((0, 3)), np.zeros(0)
    k = X.shape[1]
    if k not in (3, 4):
        raise FlowSolverError(f"inlet facets with {k} geometry nodes: only affine quadrilaterals (4) and "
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


class NipFlow:
    """Fixed-mesh flow solver.  ``inlet(points (n,3), t) -> (n,3)`` gives the inlet velocity [m/s]."""

    def __init__(self, mesh, facet_tags, geo, settings: FlowSettings, table: DPCTable, inlet, tags=None):
        import dolfinx_solver  # noqa: F401
        import dolfinx
        import dolfinx.fem.petsc  # noqa: F401
        import ufl
        from petsc4py import PETSc

        from meshes.nip_mesh import TAGS

        self.mesh, self.ft, self.geo, self.s, self.table, self.inlet = mesh, facet_tags, geo, settings, table, inlet
        self.tags = tags or TAGS
        self.comm = mesh.comm
        s = settings
        R = geo.radius
        self.v_roll = s.omega_roll * R
        self.rate_ref = self.v_roll / geo.gap
        self.rate0_target = s.strain_rate_reg
        gdim = 3
        cell = mesh.basix_cell()
        import basix.ufl
        self.V = dolfinx.fem.functionspace(mesh, basix.ufl.element("Lagrange", cell, s.velocity_degree, shape=(gdim,)))
        self.Q = dolfinx.fem.functionspace(mesh, ("Lagrange", 1))
        V, Q = self.V, self.Q
        self.u = dolfinx.fem.Function(V, name="velocity")
        self.u_lag = dolfinx.fem.Function(V)
        self.u_in = dolfinx.fem.Function(V)
        self.rho = dolfinx.fem.Function(Q, name="relative_density")
        self.rho_n = dolfinx.fem.Function(Q)
        self.rho.x.array[:] = s.inlet_density
        self.rho_n.x.array[:] = s.inlet_density
        # BDF2 history (time_scheme.py): ρ_{n−1}, u_{n−1} (post-ceiling values of the accepted steps), the previous
        # accepted step h_prev (None: no history, the next step is backward Euler), the velocity u* the density is
        # advected with, and the BDF2 term of the mass record (see _advance_history)
        self.rho_nm1 = dolfinx.fem.Function(Q)
        self.rho_nm1.x.array[:] = s.inlet_density
        self.u_nm1 = dolfinx.fem.Function(V)
        self.u_adv = dolfinx.fem.Function(V, name="advecting_velocity")
        self.h_prev = None
        self.mass_history = 0.0
        self._first_step = False      # the first step after initialise (its start state is not recorded)
        self.coef = {k: dolfinx.fem.Function(Q, name=k) for k in ("Pa", "A", "A_t", "B")}
        self._update_coefficients()
        self.rate0 = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.rate0_start_rel * self.rate_ref))
        self.c_v = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.viscosity_rel / self.rate_ref))
        self.v0 = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.friction_smoothing_rel * self.v_roll))
        self.dt_c = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.dt))
        self.bdf_c = [dolfinx.fem.Constant(mesh, PETSc.ScalarType(a)) for a in EULER]   # a0, a1, a2

        x = ufl.SpatialCoordinate(mesh)
        self.x_ufl = x
        # Q2 hexahedra with 2x2x2 Gauss points (degree <= 3) admit hourglass modes (see fem/verify.py, die column)
        qd = s.quad_degree or (4 if mesh.topology.cell_name() == "hexahedron" else 2)
        md = {"quadrature_degree": qd}
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=md)
        self.ds = ds
        dx = ufl.Measure("dx", domain=mesh, metadata=md)
        self.dx = dx
        h = ufl.CellDiameter(mesh)
        T = self.tags

        def roll_normal(side):
            ya = side * geo.y_axis
            r = ufl.as_vector((0.0, ya - x[1], geo.z_gap - x[2]))
            return r / ufl.sqrt(ufl.dot(r, r))

        def roll_speed(side):
            # ω = (−side ω_R, 0, 0): the surface of either roll moves with +z at the gap
            om = ufl.as_vector((-side * s.omega_roll, 0.0, 0.0))
            rr = ufl.as_vector((0.0, x[1] - side * geo.y_axis, x[2] - geo.z_gap))
            return ufl.cross(om, rr)

        zero = ufl.as_vector((0.0, 0.0, 0.0))
        ey = ufl.as_vector((0.0, 1.0, 0.0))
        ex = ufl.as_vector((1.0, 0.0, 0.0))
        walls = [("upper_roll", roll_normal(+1), roll_speed(+1), s.roll_friction),
                 ("lower_roll", roll_normal(-1), roll_speed(-1), s.roll_friction),
                 ("left_seal", -ex, zero, s.seal_friction), ("right_seal", ex, zero, s.seal_friction)]
        wall_ids = set(int(v) for part in self.comm.allgather(np.unique(facet_tags.values).tolist()) for v in part)
        if T["chamber_walls"] in wall_ids:
            # y = +H (normal +e_y) and y = −H (−e_y): sign(y) picks the side
            walls.append(("chamber_walls", ufl.sign(x[1]) * ey, zero, s.chamber_friction))
        self.walls = walls
        self.normals = {name: n for name, n, _, _ in walls}
        self.wall_speed = {name: vw for name, _, vw, _ in walls}

        self.B = self.coef["B"]
        Pa, A, A_t, B = (self.coef[k] for k in ("Pa", "A", "A_t", "B"))

        def sigma(w):
            return stress_ufl(ufl.sym(ufl.grad(w)), Pa, A, A_t, B, self.rate0, self.c_v)

        self.sigma = sigma
        u, v = self.u, ufl.TestFunction(V)
        kappa = s.penalty * B / (self.rate_ref * h)
        F = ufl.inner(sigma(u), ufl.sym(ufl.grad(v))) * dx
        sig_lag = sigma(self.u_lag)
        self.pn_lag = {}
        for name, n, vw, mu in walls:
            pn = ufl.max_value(-ufl.dot(n, ufl.dot(sig_lag, n)), 0.0)
            self.pn_lag[name] = pn
            sl = u - vw
            st = sl - ufl.dot(sl, n) * n
            F += kappa * ufl.dot(u, n) * ufl.dot(v, n) * ds(T[name])
            if mu > 0:
                F += mu * pn * ufl.dot(st, v) / ufl.sqrt(ufl.dot(st, st) + self.v0 ** 2) * ds(T[name])
        self.F = F
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        inlet_facets = facet_tags.find(T["inlet"])
        self.inlet_dofs = dolfinx.fem.locate_dofs_topological(V, fdim, inlet_facets)
        self.inlet_xyz = V.tabulate_dof_coordinates()[self.inlet_dofs]
        self.inlet_wall_normals = self._inlet_wall_normals(self.inlet_xyz)
        # flux weights ∫_inlet φ_i dA of the z components of the owned inlet dofs: the discrete inflow of a nodal
        # inlet field is Σ_i w_i u_z,i exactly (the inlet is the plane z = z_in), used to keep the prescribed flux
        # when the wall-normal component is removed on the inlet edge nodes (see _set_inlet)
        _wf = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(
            ufl.TestFunction(V)[2] * ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags)(T["inlet"])))
        _wf.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        n_own_u = V.dofmap.index_map.size_local
        own = self.inlet_dofs < n_own_u
        self._inlet_own = own
        self._inlet_wz = _wf.array_r.reshape(-1, 3)[self.inlet_dofs[own], 2].copy()
        _wf.destroy()
        # quadrature of the owned inlet facets, independent of the FEM basis: the prescribed flux is the inlet
        # callable's own integral ∫ u_z dA over the FEM inlet section (see _set_inlet and inlet_quadrature)
        n_own_f = mesh.topology.index_map(fdim).size_local
        own_f = inlet_facets[inlet_facets < n_own_f]
        nodes = dolfinx.mesh.entities_to_geometry(mesh, fdim, own_f, False)
        self._inlet_qx, self._inlet_qw = inlet_quadrature(mesh.geometry.x[nodes], geo.w_roll,
                                                          2.0 * float(geo.half_height(geo.z_in)))
        if s.inlet_components == "axial":
            # only u_z is prescribed (thesis fig. 3.12: the axial CG velocity is assigned to the inlet nodes);
            # u_x, u_y are free (zero tangential traction), decided by the powder and the walls
            self.V_z, _ = V.sub(2).collapse()
            self.u_in_z = dolfinx.fem.Function(self.V_z)
            _dz = dolfinx.fem.locate_dofs_topological((V.sub(2), self.V_z), fdim, inlet_facets)
            # the collapsed dof of each inlet block dof's z component (same nodes, same order as inlet_dofs)
            inv = np.full(V.dofmap.index_map_bs * (V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts),
                          -1, dtype=np.int64)
            inv[np.asarray(_dz[0])] = np.asarray(_dz[1])
            self._inlet_zdofs = inv[3 * np.asarray(self.inlet_dofs, dtype=np.int64) + 2]
            if np.any(self._inlet_zdofs < 0):
                raise FlowSolverError("inlet: z dofs of the collapsed space do not match the inlet nodes")
            self.bc_u = dolfinx.fem.dirichletbc(self.u_in_z, _dz, V.sub(2))
        else:
            self.bc_u = dolfinx.fem.dirichletbc(self.u_in, self.inlet_dofs)
        bcs_u = [self.bc_u]
        if s.outlet == "ribbon_speed":
            # the ribbon leaves the minimum gap with the roll surface speed (u_z = ω_R R)
            # and along z (u_y = 0: both roll surfaces move along z at the gap); u_x is free
            out_f = facet_tags.find(T["outlet"])
            out_dofs = dolfinx.fem.locate_dofs_topological(V.sub(2), fdim, out_f)
            bcs_u.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(self.v_roll), out_dofs, V.sub(2)))
            out_dofs_y = dolfinx.fem.locate_dofs_topological(V.sub(1), fdim, out_f)
            bcs_u.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(0.0), out_dofs_y, V.sub(1)))

        opts = {"snes_type": "newtonls", "snes_linesearch_type": "bt", "snes_rtol": s.snes_rtol,
                "snes_atol": 1e-12, "snes_stol": 0.0, "snes_max_it": s.snes_max_it, **_debug_opts()}
        if s.linear_solver == "mumps":
            opts.update({"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})
        else:
            opts.update({"ksp_type": "gmres", "ksp_rtol": 1e-10, "ksp_max_it": 500, "pc_type": "gamg",
                         "ksp_gmres_restart": 200})
        NonlinearProblem = dolfinx.fem.petsc.NonlinearProblem
        self._prefix = f"nipflow_{id(self)}_"
        self.problem = NonlinearProblem(F, self.u, bcs=bcs_u, petsc_options_prefix=self._prefix,
                                        petsc_options=opts, form_compiler_options={"scalar_type": np.float64})
        if s.linear_solver == "gamg":
            self._set_near_nullspace()

        # density: BDF2 (or backward Euler) + SUPG (see module docstring), advected with u* = u_adv
        rt, w = ufl.TrialFunction(Q), ufl.TestFunction(Q)
        nvec_ = ufl.FacetNormal(mesh)
        ua = self.u_adv
        a0, a1, a2 = self.bdf_c
        umag = ufl.sqrt(ufl.dot(ua, ua) + 1e-30)
        tau = 1.0 / ufl.sqrt((2.0 / self.dt_c) ** 2 + (2.0 * umag / h) ** 2)
        wt = w + tau * ufl.dot(ua, ufl.grad(w))
        # conservative weak form integrated by parts: the walls carry no mass flux by construction (their discrete
        # u·n, from the penalty and the faceted geometry, is not allowed to leak mass); inlet/outlet fluxes explicit
        # inflow flux imposed weakly (upwind: ρ = ρ_in on the inlet), so the discrete mass balance is exact:
        # d/dt ∫ρ = ∫_in ρ_in |u·n| − ∫_out ρ u·n (a strong Dirichlet ρ = ρ_in made the inflow depend on the first
        # element layer: 5 % mass imbalance on the quick mesh)
        self.rho_in_c = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.inlet_density))
        a = (a0 * rt / self.dt_c * w - rt * ufl.dot(ua, ufl.grad(w))) * dx
        a += rt * ufl.dot(ua, nvec_) * w * ds(T["outlet"])
        a += tau * ufl.dot(ua, ufl.grad(w)) * (a0 * rt / self.dt_c + ufl.div(rt * ua)) * dx
        L = (-(a1 * self.rho_n + a2 * self.rho_nm1) / self.dt_c * wt * dx
             - self.rho_in_c * ufl.dot(ua, nvec_) * w * ds(T["inlet"]))
        self.rho_problem = dolfinx.fem.petsc.LinearProblem(
            a, L, u=self.rho, bcs=[], petsc_options_prefix=self._prefix + "rho_",
            petsc_options={"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})

        # diagnostics forms
        nvec = ufl.FacetNormal(mesh)
        self._form_flux = {"inlet": dolfinx.fem.form(self.rho_in_c * ufl.dot(u, nvec) * ds(T["inlet"])),
                           "outlet": dolfinx.fem.form(self.rho * ufl.dot(u, nvec) * ds(T["outlet"]))}
        leak = sum(self.rho * ufl.dot(u, nvec) * ds(T[name]) for name, *_ in walls)
        self._form_leak = dolfinx.fem.form(leak)
        self._form_mass = dolfinx.fem.form(self.rho * ufl.dx)
        self._form_inlet_area = dolfinx.fem.form(1.0 * ds(T["inlet"]))
        self.A_inlet = self._assemble(self._form_inlet_area)
        # lumped P1 mass ∫φ_i dx on the owned dofs: ∫ρ dx = Σ_i ρ_i ∫φ_i dx exactly (Σφ_i = 1), so the mass the
        # clip to [ρ_floor, ρ_ceiling] removes (a sink that breaks the otherwise exact discrete mass balance) is
        # Σ_i (ρ_i − clip(ρ_i)) ∫φ_i dx
        _m = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(w * ufl.dx))
        _m.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._m_lump = _m.array_r[: self.Q.dofmap.index_map.size_local].copy()
        _m.destroy()
        self._ceiling = None
        if s.ceiling_mode == "conserve":
            from .ceiling import CeilingRedistributor
            self._ceiling = CeilingRedistributor(self.Q, self._m_lump)
        self.t = 0.0
        self.started = False
        self.reports: list[StepReport] = []
        #: advect ρ with the extrapolated u* under BDF2 (second order in the (ρ, u) coupling).  Off: at T_S/24 on
        #: the quick verification domain the extrapolated scheme is unstable (the gap density runs away, uniform
        #: inlet too; stable at T_S/48), so ρ is advected with the lagged u_n (docs/fem-flow.md "Time")
        self.velocity_extrapolation = bool(s.velocity_extrapolation) and s.time_scheme == "bdf2"

    # ------------------------------------------------------------------ helpers
    def _set_near_nullspace(self):
        import dolfinx
        from petsc4py import PETSc
        x = self.V.tabulate_dof_coordinates()
        n_local = self.V.dofmap.index_map.size_local
        bs = 3
        vecs = []
        for k in range(6):
            vec = dolfinx.la.vector(self.V.dofmap.index_map, bs)
            a = vec.array.reshape(-1, 3)
            if k < 3:
                a[:, k] = 1.0
            else:
                i, j = [(0, 1), (1, 2), (2, 0)][k - 3]
                a[:, i] = -x[:, j]
                a[:, j] = x[:, i]
            vecs.append(vec)
        basis = [dolfinx.la.petsc.create_petsc_vector_wrap(v) if hasattr(dolfinx.la.petsc, "create_petsc_vector_wrap")
                 else PETSc.Vec().createWithArray(v.array[: n_local * bs], comm=self.comm) for v in vecs]
        ns = PETSc.NullSpace().create(vectors=basis, comm=self.comm)
        self.problem.A.setNearNullSpace(ns)

    def _update_coefficients(self):
        c = dpc_parameters(self.rho.x.array, self.table)
        for k in ("Pa", "A", "A_t", "B"):
            self.coef[k].x.array[:] = getattr(c, k)

    def _inlet_wall_normals(self, xyz):
        """Unit normals of the walls an inlet node lies on (list of (index array, normals (k,3)))."""
        g = self.geo
        tol = 1e-9 + 1e-6 * g.gap
        out = []
        for sgn in (-1.0, 1.0):
            i = np.flatnonzero(np.abs(xyz[:, 0] - sgn * 0.5 * g.w_roll) < tol)
            out.append((i, np.tile([sgn, 0.0, 0.0], (len(i), 1))))
            hy = float(g.half_height(g.z_in))
            i = np.flatnonzero(np.abs(xyz[:, 1] - sgn * hy) < tol)
            if g.z_meet > g.z_in + 1e-12:       # chamber wall
                n = np.tile([0.0, sgn, 0.0], (len(i), 1))
            else:                               # roll surface
                r = np.column_stack([0 * i, sgn * g.y_axis - xyz[i, 1], g.z_gap - xyz[i, 2]])
                n = r / np.linalg.norm(r, axis=1)[:, None]
            out.append((i, n))
        return out

    def _set_inlet(self, t):
        vals = np.asarray(self.inlet(self.inlet_xyz, t), float).reshape(-1, 3).copy()
        if not np.all(np.isfinite(vals)):
            raise FlowSolverError(f"inlet velocity at t = {t:.6g} s contains non-finite values")
        # the inlet nodes on a wall move along it (u·n = 0 there), else the first element row leaks through the wall;
        # the removed normal component would also remove a mesh-dependent part of the prescribed feed (measured:
        # 8, 4, 2, 1 % of a uniform inflow on the quick domain with Q1 and n_y = 2, 4, 8, 16, whose edge nodes lie
        # on the roll at 23.6°), so the whole inlet field is rescaled to the flux it had before the projection
        #
        # The prescribed flux is the callable's own integral over the inlet section, Q = ∫ u_z dA, by a fine
        # quadrature independent of the mesh (inlet_quadrature), not the nodal field's discrete flux Σ_i w_i u_z,i:
        # with the coarse inlet rows of the nip mesh (n_y = 2..4 elements over the 6 cm inlet height of the quick
        # scene) the nodal sampling of a CG field with zero patches and steep edges missed it by −41 % / +24 % /
        # +16 % at h = 4 / 2.86 / 2 mm, so the same CG field fed the FEM three different throughputs
        # (docs/notes/2026-12-fem-flow-history.md, "Inlet flux of a CG field").  The nodal field keeps its shape and is scaled to Q.
        q_nodal = self.comm.allreduce(float(np.dot(self._inlet_wz, vals[self._inlet_own, 2])))
        q_cb = self.comm.allreduce(float(np.dot(
            self._inlet_qw, np.asarray(self.inlet(self._inlet_qx, t), float).reshape(-1, 3)[:, 2])))
        q0 = q_cb if q_cb > 0 else q_nodal
        if self.s.inlet_components == "axial":
            # u_z only: the lateral components are not prescribed, so nothing is removed on the wall nodes (the
            # wall penalty sets u·n = 0 there through the free u_x, u_y)
            vals[:, :2] = 0.0
        else:
            for i, n in self.inlet_wall_normals:
                vals[i] -= np.sum(vals[i] * n, axis=1)[:, None] * n
        q1 = self.comm.allreduce(float(np.dot(self._inlet_wz, vals[self._inlet_own, 2])))
        if q0 > 0 and q1 > 0:
            vals *= q0 / q1
        self.inlet_flux_nodal, self.inlet_flux_prescribed = q_nodal, q0
        self.u_in.x.array.reshape(-1, 3)[self.inlet_dofs] = vals
        self.u_in.x.scatter_forward()
        if self.s.inlet_components == "axial":
            self.u_in_z.x.array[self._inlet_zdofs] = vals[:, 2]
            self.u_in_z.x.scatter_forward()

    def _assemble(self, form):
        import dolfinx
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(form))

    def inlet_rate(self, t) -> float:
        """∫_inlet u_z dA at time t from the inlet callable [m³/s] (volume rate of the powder at ρ_in)."""
        self._set_inlet(t)
        import dolfinx
        import ufl
        f = dolfinx.fem.form(ufl.dot(self.u_in, ufl.as_vector((0.0, 0.0, 1.0))) * self.ds(self.tags["inlet"]))
        return self._assemble(f)

    def check_feed(self, times) -> dict:
        """Raise InletOverfeedError if the mean inlet mass flow exceeds ρ_ceiling A_gap ω_R R."""
        q_t, nod_t = [], []
        for t in times:
            q_t.append(self.inlet_rate(t))
            nod_t.append(self.inlet_flux_nodal)
        q = float(np.mean(q_t))
        nodal = float(np.mean(nod_t))
        qmax = self.s.density_ceiling * self.geo.gap * self.geo.w_roll * self.v_roll
        rho_gap = self.s.inlet_density * q / (self.geo.gap * self.geo.w_roll * self.v_roll)
        if q * self.s.inlet_density >= qmax:
            raise InletOverfeedError(
                f"inlet feed {q:.4g} m^3/s at relative density {self.s.inlet_density} needs a ribbon density of {rho_gap:.3f} "
                f"at the roll speed {self.v_roll:.4g} m/s through the gap {self.geo.gap} m x {self.geo.w_roll} m, "
                f"above the allowed ceiling {self.s.density_ceiling}: lower the inlet velocity or raise the roll speed")
        if q <= 0:
            raise InletOverfeedError(f"inlet volume rate {q:.4g} m^3/s must be positive (flow along +z)")
        # the nodal sampling's own flux over the prescribed one (1 = the mesh resolves the inlet field)
        return {"inlet_volume_rate": q, "ribbon_density_estimate": rho_gap,
                "inlet_nodal_flux_ratio": nodal / q if q else float("nan")}

    def diagnostics(self) -> dict:
        """Inlet and outlet mass rates at the current state, and ``mass_total`` = ∫ρ dx + ``mass_history``: the
        stored mass whose step change the scheme balances exactly against in − out − clipped (under BDF2 the
        balance of a step holds for a0 ΔM − a2 ΔM_prev, see :meth:`_advance_history`; 0 under Euler)."""
        q_in = -self._assemble(self._form_flux["inlet"])
        q_out = self._assemble(self._form_flux["outlet"])
        m = self._assemble(self._form_mass)
        return {"mass_in": q_in, "mass_out": q_out, "mass_leak": self._assemble(self._form_leak),
                "mass_total": m + self.mass_history, "mass_density_integral": m}

    # ------------------------------------------------------------------ time scheme
    def reset_history(self):
        """Forget the BDF2 history: the next step is backward Euler (the start, a resume without history)."""
        self.h_prev = None
        self.rho_nm1.x.array[:] = self.rho.x.array
        self.u_nm1.x.array[:] = self.u.x.array

    def set_history(self, rho_prev, u_prev, h_prev, mass_history: float = 0.0):
        """Install a stored BDF2 history (checkpoint.py): ρ_{n−1}, u_{n−1} (local dof arrays with ghosts, or
        None to keep the present ones), the step h_prev that led to the present state (None: no history) and the
        BDF2 term of the mass record."""
        if rho_prev is not None:
            self.rho_nm1.x.array[:] = rho_prev
            self.rho_nm1.x.scatter_forward()
        if u_prev is not None:
            self.u_nm1.x.array[:] = u_prev
            self.u_nm1.x.scatter_forward()
        self.h_prev = None if h_prev is None or not h_prev > 0 else float(h_prev)
        self.mass_history = float(mass_history)

    def _coefficients(self, h: float) -> tuple[tuple[float, float, float], float]:
        """(a0, a1, a2) and the velocity extrapolation factor of a step of length h from the present history."""
        if self.s.time_scheme != "bdf2":
            return EULER, 0.0
        om = extrapolation_factor(h, self.h_prev) if self.velocity_extrapolation else 0.0
        return bdf2_coefficients(h, self.h_prev), om

    def _lumped_mass(self, arr) -> float:
        n_own = self.Q.dofmap.index_map.size_local
        return float(np.dot(self._m_lump, arr[:n_own]))

    def _advance_history(self, h: float, coef, dm_clip: float, rho_save: np.ndarray, u_prev: np.ndarray):
        """After an accepted step of length h from (ρ_n = ``rho_save``, u_n = ``u_prev``) to the present state.

        The mass identity of the step (w = 1 in the density form; the SUPG term vanishes) is
        a0 (ΔM + C) − a2 ΔM_prev = h (in − out), ΔM = M_{n+1} − M_n and ΔM_prev = M_n − M_{n−1} of the post-ceiling
        masses M = ∫ρ dx, C the clipped mass.  The record's stored mass is M + E with E accumulating
        (a0 − 1)(ΔM + C) − a2 ΔM_prev, so that its change per step is h (in − out) − C as under backward Euler
        (where E = 0).  The first (Euler) step of a run sets E = ½ (ΔM + C), what the next step at ω = 1 takes
        back, so that E = ½ (ΔM + C) (+ ½ the clipped mass so far) at a constant step and vanishes in a steady state
        (else the start's ½ ΔM stayed in the record: −1.3 % of ∫ρ on the quick mesh); the state before that first
        step is never recorded, so no recorded budget sees it."""
        a0, _, a2 = coef
        if self.s.time_scheme == "bdf2":
            loc = np.array([self._lumped_mass(self.rho.x.array), self._lumped_mass(rho_save),
                            self._lumped_mass(self.rho_nm1.x.array)])
            m_new, m_n, m_nm1 = self.comm.allreduce(loc)
            dm_prev = (m_n - m_nm1) if self.h_prev is not None else 0.0
            if self._first_step:
                a0, a2 = 1.5, 0.0
            self.mass_history += (a0 - 1.0) * (m_new - m_n + dm_clip) - a2 * dm_prev
        self._first_step = False
        self.rho_nm1.x.array[:] = rho_save
        self.u_nm1.x.array[:] = u_prev
        self.h_prev = h

    # ------------------------------------------------------------------ solves
    def _newton(self) -> int:
        snes = self.problem.solver
        # absolute tolerance from the force scale max(B)·A_inlet: the residual's round-off floor sits ~1e-12 below it
        bmax = self.comm.allreduce(float(np.max(self.coef["B"].x.array)), op=_max())
        snes.setTolerances(atol=1e-10 * bmax * self.A_inlet, rtol=self.s.snes_rtol)
        try:
            self.problem.solve()
        except Exception as exc:  # PETSc errors
            raise FlowSolverError(f"Newton solve raised: {exc}") from exc
        reason = snes.getConvergedReason()
        its = snes.getIterationNumber()
        if reason <= 0:
            return -abs(reason) if reason != 0 else -99
        if not np.all(np.isfinite(self.u.x.array)):
            raise FlowSolverError("velocity contains non-finite values after a converged Newton solve")
        return its

    def _solve_velocity(self, passes: int) -> tuple[int, int]:
        """Fixed-point passes on the lagged friction pressure; returns (Newton iterations, passes) or raises."""
        total = 0
        for k in range(passes):
            self.u_lag.x.array[:] = self.u.x.array
            its = self._newton()
            if its < 0:
                return its, k
            total += its
            du = self.u.x.petsc_vec.copy()
            du.axpy(-1.0, self.u_lag.x.petsc_vec)
            rel = du.norm() / max(self.u.x.petsc_vec.norm(), 1e-300)
            if rel < 1e-4:
                return total, k + 1
        return total, passes

    def initialise(self, t0: float = 0.0):
        """First velocity solve at t0 with continuation in ε̇_0 from rate0_start down to the target."""
        s = self.s
        self.t = t0
        self._set_inlet(t0)
        self.u.x.array[:] = 0.0
        ubar = self.u_in.x.array.reshape(-1, 3)[self.inlet_dofs].mean(axis=0) if len(self.inlet_dofs) else np.zeros(3)
        ubar = self.comm.allreduce(ubar * len(self.inlet_dofs)) / max(self.comm.allreduce(len(self.inlet_dofs)), 1)
        self.u.x.array.reshape(-1, 3)[:] = ubar
        r0 = s.rate0_start_rel * self.rate_ref
        n_cont = max(1, int(math.ceil(2 * math.log10(r0 / self.rate0_target)))) if r0 > self.rate0_target else 0
        levels = list(np.geomspace(r0, self.rate0_target, n_cont + 1)) if n_cont else [self.rate0_target]
        for lev in levels:
            self.rate0.value = lev
            self.v0.value = max(s.friction_smoothing_rel, min(lev / self.rate_ref, 1.0)) * self.v_roll
            its, k = self._solve_velocity(s.initial_passes)
            if its < 0:
                raise FlowSolverError(f"initial velocity solve failed at eps0 = {lev:.3g} 1/s: "
                                      f"{_SNES_REASONS.get(its, its)}; try a larger rate0_start_rel or viscosity_rel")
        # v_0 followed ε̇_0 down to max(v_0, ε̇_0 / ε̇_ref); a smaller friction_smoothing_rel is continued on its own
        v_now, v_target = float(self.v0.value), s.friction_smoothing_rel * self.v_roll
        if v_target < v_now * (1 - 1e-12):
            n_v = max(1, int(math.ceil(2 * math.log10(v_now / v_target))))
            for v in np.geomspace(v_now, v_target, n_v + 1)[1:]:
                self.v0.value = v
                its, k = self._solve_velocity(s.initial_passes)
                if its < 0:
                    raise FlowSolverError(f"initial velocity solve failed at v0 = {v:.3g} m/s: "
                                          f"{_SNES_REASONS.get(its, its)}; try a larger friction_smoothing_rel")
        self.reset_history()
        self.mass_history = 0.0
        self._first_step = True
        self.started = True

    def resume_state(self):
        """After u, ρ and t were set from a checkpoint: the DPC coefficients from ρ and the regularisation at the
        values ``initialise`` ends with (ε̇_0 and v_0 at their targets), so that the next step continues the run.
        The BDF2 history is cleared (the next step is backward Euler) unless :meth:`set_history` installs the
        stored one afterwards (checkpoint.restore does)."""
        self.u.x.scatter_forward()
        self.rho.x.scatter_forward()
        self._update_coefficients()
        self.rate0.value = self.rate0_target
        self.v0.value = self.s.friction_smoothing_rel * self.v_roll
        self._set_inlet(self.t)
        self.reset_history()
        self.mass_history = 0.0
        self.started = True

    def step(self, dt: float | None = None) -> StepReport:
        """Advance ρ (and u) from t to t + dt, halving dt on Newton failure (up to max_cuts times).

        Each accepted sub-step moves the BDF2 history on (ρ_{n−1}, u_{n−1}, h_prev = its length); a failed one
        leaves it as it was, so the retried half step takes ω = h/2 over the last accepted step."""
        import dolfinx
        if not self.started:
            self.initialise(self.t)
        s = self.s
        dt = s.dt if dt is None else dt
        msgs = []
        u_save = self.u.x.array.copy()
        rho_save = self.rho.x.array.copy()
        cuts, done, t_end = 0, 0.0, self.t + dt
        its_total, passes_total = 0, 0
        lo = hi = 0
        m_clip = m_moved = 0.0
        h = dt
        while done < dt * (1 - 1e-12):
            h = min(h, t_end - (self.t))
            self.dt_c.value = h
            coef, om = self._coefficients(h)
            for c, v in zip(self.bdf_c, coef):
                c.value = v
            ua = self.u_adv.x.array
            ua[:] = self.u.x.array
            if om:
                ua += om * (self.u.x.array - self.u_nm1.x.array)
            self.rho_n.x.array[:] = self.rho.x.array
            # density with the current (or extrapolated) velocity, then the velocity with the new density
            self.rho_problem.solve()
            self.rho.x.scatter_forward()
            r = self.rho.x.array
            if not np.all(np.isfinite(r)):
                raise FlowSolverError(f"relative density became non-finite at t = {self.t + h:.6g} s "
                                      f"(velocity max {np.max(np.abs(self.u.x.array)):.3g} m/s)")
            n_own = self.Q.dofmap.index_map.size_local
            dm_moved = self._ceiling.apply(self.rho, s.density_ceiling) if self._ceiling is not None else 0.0
            nl = int(np.sum(r[:n_own] < s.density_floor))
            nh = int(np.sum(r[:n_own] > s.density_ceiling))
            dm_clip = float(np.dot(self._m_lump, r[:n_own] - np.clip(r[:n_own], s.density_floor, s.density_ceiling)))
            np.clip(r, s.density_floor, s.density_ceiling, out=r)
            self._update_coefficients()
            self._set_inlet(self.t + h)
            its, k = self._solve_velocity(s.friction_passes)
            if its < 0:
                if cuts >= s.max_cuts:
                    raise FlowSolverError(f"Newton failed at t = {self.t + h:.6g} s after {cuts} step cuts "
                                          f"(dt = {h:.3g} s): {_SNES_REASONS.get(its, its)}")
                cuts += 1
                msg = (f"t = {self.t:.6g} s: Newton failed ({_SNES_REASONS.get(its, its)}), cutting the step "
                       f"{h:.3g} -> {h / 2:.3g} s")
                log.warning(msg)
                msgs.append(msg)
                self.u.x.array[:] = u_save
                self.rho.x.array[:] = self.rho_n.x.array
                self._update_coefficients()
                h *= 0.5
                continue
            its_total += its
            passes_total += k
            lo += self.comm.allreduce(nl)
            hi += self.comm.allreduce(nh)
            dm_clip = self.comm.allreduce(dm_clip)
            m_clip += dm_clip
            m_moved += dm_moved
            self._advance_history(h, coef, dm_clip, self.rho_n.x.array, u_save)
            self.t += h
            done += h
            u_save = self.u.x.array.copy()
        rmin = self.comm.allreduce(float(np.min(self.rho.x.array)), op=_min())
        rmax = self.comm.allreduce(float(np.max(self.rho.x.array)), op=_max())
        rep = StepReport(self.t, dt, its_total, passes_total, cuts, lo, hi, rmin, rmax, msgs, m_clip, m_moved)
        self.reports.append(rep)
        return rep


def _min():
    from mpi4py import MPI
    return MPI.MIN


def _max():
    from mpi4py import MPI
    return MPI.MAX


def _debug_opts() -> dict:
    import os
    return {"snes_monitor": None, "snes_linesearch_monitor": None} if os.environ.get("ROLLCOMP_SNES_MONITOR") else {}
