"""State of the Eulerian rigid-viscoplastic nip flow (velocity u, relative density ρ) and its time step.

Mesh -> spaces (u: Lagrange of ``velocity_degree``, ρ: P1) -> forms (forms.py: momentum with the wall friction,
density transport) -> conditions (inlet.py; outlet u_z = ω_R R, u_y = 0 with ``outlet="ribbon_speed"``) -> step.
A step solves ρ with the lagged (or, with ``velocity_extrapolation``, extrapolated) velocity u*, moves the mass
above ρ_ceiling to the neighbours (ceiling.py, ``ceiling_mode="conserve"``), clips what is still outside
[ρ_floor, ρ_ceiling] (the only mass sink: d/dt∫ρ = in − out − clipped, reported), then solves u with the new ρ,
halving the step on a Newton failure.  Units: SI (m, s, Pa); ρ relative (−).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from fem.dpc import DPCTable, dpc_parameters, stress_ufl
from meshes.nip_mesh import TAGS

from .ceiling import CeilingRedistributor
from .forms import density_forms, momentum_form, walls
from .inlet import Inlet
from .settings import FlowSettings
from .time_scheme import EULER, bdf2_coefficients, extrapolation_factor

__all__ = ["NipFlow", "FlowSolverError", "StepReport"]

log = logging.getLogger("rollcomp.fem.flow")


class FlowSolverError(RuntimeError):
    """The flow solve failed (non-finite values, Newton failure after all step cuts)."""


@dataclass
class StepReport:
    """What one :meth:`NipFlow.step` did (times in s)."""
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


class NipFlow:
    """The flow's state (u, ρ, their BDF2 history, t) and :meth:`step`; ``inlet(points (n, 3), t) -> (n, 3)`` is the
    inlet velocity [m/s]."""

    def __init__(self, mesh, facet_tags, geo, settings: FlowSettings, table: DPCTable, inlet, tags=None):
        import basix.ufl
        import dolfinx
        import dolfinx.fem.petsc  # noqa: F401
        import ufl
        from petsc4py import PETSc

        self.mesh, self.ft, self.geo, self.s, self.table = mesh, facet_tags, geo, settings, table
        self.tags = T = tags or TAGS
        self.comm = mesh.comm
        s = settings
        self.v_roll = s.omega_roll * geo.radius
        self.rate_ref = self.v_roll / geo.gap
        self.rate0_target = s.strain_rate_reg

        # spaces and state; the BDF2 history ρ_{n−1}, u_{n−1} holds the post-ceiling values of accepted steps, h_prev
        # the last accepted step (None: the next step is backward Euler), mass_history the BDF2 term of the record
        self.V = V = dolfinx.fem.functionspace(
            mesh, basix.ufl.element("Lagrange", mesh.basix_cell(), s.velocity_degree, shape=(3,)))
        self.Q = Q = dolfinx.fem.functionspace(mesh, ("Lagrange", 1))
        self.u = dolfinx.fem.Function(V, name="velocity")
        self.u_lag = dolfinx.fem.Function(V)
        self.u_nm1 = dolfinx.fem.Function(V)
        self.u_adv = dolfinx.fem.Function(V, name="advecting_velocity")
        self.rho = dolfinx.fem.Function(Q, name="relative_density")
        self.rho_n = dolfinx.fem.Function(Q)
        self.rho_nm1 = dolfinx.fem.Function(Q)
        for f in (self.rho, self.rho_n, self.rho_nm1):
            f.x.array[:] = s.inlet_density
        self.h_prev = None
        self.mass_history = 0.0
        self._first_step = False      # the first step after initialise (its start state is not recorded)
        self.coef = {k: dolfinx.fem.Function(Q, name=k) for k in ("Pa", "A", "A_t", "B")}
        self._update_coefficients()
        self.B = self.coef["B"]
        self.rate0 = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.rate0_start_rel * self.rate_ref))
        self.c_v = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.viscosity_rel / self.rate_ref))
        self.v0 = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.friction_smoothing_rel * self.v_roll))
        self.dt_c = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.dt))
        self.bdf_c = [dolfinx.fem.Constant(mesh, PETSc.ScalarType(a)) for a in EULER]   # a0, a1, a2
        self.rho_in_c = dolfinx.fem.Constant(mesh, PETSc.ScalarType(s.inlet_density))

        # measures: Q2 hexahedra with 2x2x2 Gauss points (degree <= 3) admit hourglass modes (fem/verify.py, die column)
        qd = s.quad_degree or (4 if mesh.topology.cell_name() == "hexahedron" else 2)
        md = {"quadrature_degree": qd}
        self.ds = ds = ufl.Measure("ds", domain=mesh, subdomain_data=facet_tags, metadata=md)
        self.dx = dx = ufl.Measure("dx", domain=mesh, metadata=md)
        h = ufl.CellDiameter(mesh)
        self.x_ufl = x = ufl.SpatialCoordinate(mesh)

        # momentum
        Pa, A, A_t, B = (self.coef[k] for k in ("Pa", "A", "A_t", "B"))

        def sigma(w):
            return stress_ufl(ufl.sym(ufl.grad(w)), Pa, A, A_t, B, self.rate0, self.c_v)

        self.sigma = sigma
        tag_ids = set(int(v) for part in self.comm.allgather(np.unique(facet_tags.values).tolist()) for v in part)
        self.walls = walls(x, geo, s, chamber=T["chamber_walls"] in tag_ids)
        self.normals = {w.name: w.n for w in self.walls}
        self.wall_speed = {w.name: w.v_w for w in self.walls}
        kappa = s.penalty * B / (self.rate_ref * h)
        self.F, self.pn_lag = momentum_form(sigma, self.u, ufl.TestFunction(V), self.u_lag, self.walls, kappa,
                                            self.v0, dx, ds, T)

        # conditions: the inlet (inlet.py) and the ribbon leaving the minimum gap at the roll surface speed along z
        self.inlet = Inlet(V, facet_tags, T["inlet"], geo, s.inlet_components, inlet, ds)
        bcs_u = [self.inlet.bc]
        if s.outlet == "ribbon_speed":
            fdim = mesh.topology.dim - 1
            out_f = facet_tags.find(T["outlet"])
            out_dofs = dolfinx.fem.locate_dofs_topological(V.sub(2), fdim, out_f)
            bcs_u.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(self.v_roll), out_dofs, V.sub(2)))
            out_dofs_y = dolfinx.fem.locate_dofs_topological(V.sub(1), fdim, out_f)
            bcs_u.append(dolfinx.fem.dirichletbc(PETSc.ScalarType(0.0), out_dofs_y, V.sub(1)))
        self._prefix = f"nipflow_{id(self)}_"
        self.problem = dolfinx.fem.petsc.NonlinearProblem(
            self.F, self.u, bcs=bcs_u, petsc_options_prefix=self._prefix, petsc_options=_newton_options(s),
            form_compiler_options={"scalar_type": np.float64})
        if s.linear_solver == "gamg":
            self._set_near_nullspace()

        # density transport, advected with u* = u_adv
        a, L = density_forms(Q, self.u_adv, self.rho_n, self.rho_nm1, self.bdf_c, self.dt_c, self.rho_in_c, h, dx,
                             ds, T)
        self.rho_problem = dolfinx.fem.petsc.LinearProblem(
            a, L, u=self.rho, bcs=[], petsc_options_prefix=self._prefix + "rho_",
            petsc_options={"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})

        # output: the mass rates through inlet, outlet and walls, the stored mass, the inlet area
        n = ufl.FacetNormal(mesh)
        self._form_flux = {"inlet": dolfinx.fem.form(self.rho_in_c * ufl.dot(self.u, n) * ds(T["inlet"])),
                           "outlet": dolfinx.fem.form(self.rho * ufl.dot(self.u, n) * ds(T["outlet"]))}
        self._form_leak = dolfinx.fem.form(sum(self.rho * ufl.dot(self.u, n) * ds(T[w.name]) for w in self.walls))
        self._form_mass = dolfinx.fem.form(self.rho * ufl.dx)
        self.A_inlet = self._assemble(dolfinx.fem.form(1.0 * ds(T["inlet"])))
        # lumped P1 mass ∫φ_i dx of the owned dofs: ∫ρ dx = Σ_i ρ_i ∫φ_i dx exactly (Σφ_i = 1), so the clip removes
        # Σ_i (ρ_i − clip(ρ_i)) ∫φ_i dx
        _m = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(ufl.TestFunction(Q) * ufl.dx))
        _m.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._m_lump = _m.array_r[: Q.dofmap.index_map.size_local].copy()
        _m.destroy()
        self._ceiling = None
        if s.ceiling_mode == "conserve":
            self._ceiling = CeilingRedistributor(Q, self._m_lump)
        self.t = 0.0
        self.started = False
        self.reports: list[StepReport] = []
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


    def _assemble(self, form):
        import dolfinx
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(form))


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
        back, so that E = ½ (ΔM + C) (+ ½ the clipped mass so far) at a constant step and vanishes in a steady state;
        the state before that first step is never recorded, so no recorded budget sees it."""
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
        self.inlet.set(t0)
        self.u.x.array[:] = 0.0
        self.u.x.array.reshape(-1, 3)[:] = self.inlet.mean_velocity()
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
        self.inlet.set(self.t)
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
            self.inlet.set(self.t + h)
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


def _newton_options(s: FlowSettings) -> dict:
    """PETSc options of the velocity solve: Newton with backtracking, MUMPS LU or GMRES + GAMG."""
    opts = {"snes_type": "newtonls", "snes_linesearch_type": "bt", "snes_rtol": s.snes_rtol,
            "snes_atol": 1e-12, "snes_stol": 0.0, "snes_max_it": s.snes_max_it, **_debug_opts()}
    if s.linear_solver == "mumps":
        opts.update({"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})
    else:
        opts.update({"ksp_type": "gmres", "ksp_rtol": 1e-10, "ksp_max_it": 500, "pc_type": "gamg",
                     "ksp_gmres_restart": 200})
    return opts


def _debug_opts() -> dict:
    import os
    return {"snes_monitor": None, "snes_linesearch_monitor": None} if os.environ.get("ROLLCOMP_SNES_MONITOR") else {}

