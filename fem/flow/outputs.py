"""Nip outputs from a flow state: roll contact pressure, ribbon density, traces A/B, nip and neutral angle, force and
torque per roll.  Identical on any number of MPI ranks (point values and integrals are reduced over ranks).

* contact pressure p = −n·σ(u)·n with the analytic roll normal n, L2-projected (lumped) onto P1 and sampled on the
  roll surface at (x, θ): θ is the roll angle from the gap (0 at the minimum gap, > 0 upstream),
  z = z_gap − R sin θ, |y| = y_axis − R cos θ;
* ribbon density: ρ at the minimum gap (z = z_gap, y = 0) over x;
* traces A and B at x = ∓(w_R/2 − 5 mm): peak over θ of the mean of both rolls' pressures; ρ at the gap;
* slip s = (u − v_roll)·t (t the roll surface direction, along the flow), on x = 0, mean of the two rolls: nip
  angle = the upstream end of the quasi-stick zone that reaches the gap, i.e. scanning upstream from θ = 0 the first
  θ where s falls below −f v_R (f = nip_slip_fraction); neutral angle = the same for s < 0 (the zone where the
  material is as fast as the roll or faster, the friction reversed); linear interpolation.  Johanson's nip region
  is contiguous with the gap by construction (it runs from α to the gap); an isolated slow-slip patch further
  upstream is not the nip (the "most upstream crossing" used before picked such a patch at ~20° on fine meshes and
  made the angle jump from 13.8° to 21° between two meshes, docs/notes/2026-12-fem-flow-history.md "the mesh study");
* force on each roll F = ∫ (p n − τ) ds, τ the Coulomb traction on the powder, torque T_x = ∫ [r × (p n − τ)]_x ds
  about the roll axis (N, N·m; sign: the separating force of the upper roll is +y).
"""
from __future__ import annotations

import numpy as np

from .sampling import PointSampler

__all__ = ["NipProbe", "AB_OFFSET", "nip_angle_from_slip", "kinematic_nip_angle"]

AB_OFFSET = 0.005   # m, A and B lie 5 mm from the seals (thesis 3.5.2)


def _zone_edge(theta_asc, s, level):
    """Upstream end [rad] of the zone adjacent to the gap where s ≥ ``level``: scanning θ upward from the gap
    (θ ascending), the first crossing below ``level``, linearly interpolated; 0 if s < level at the gap, the largest
    θ if s never falls below it."""
    theta_asc = np.asarray(theta_asc, float)
    s = np.asarray(s, float)
    for i in range(len(theta_asc)):
        if s[i] < level:
            if i == 0:
                return 0.0
            t0, t1, s0, s1 = theta_asc[i - 1], theta_asc[i], s[i - 1], s[i]
            return float(t0 + (level - s0) * (t1 - t0) / (s1 - s0))
    return float(theta_asc[-1])


def nip_angle_from_slip(roll_angle, slip, v_roll: float, fraction: float = 0.05) -> tuple[float, float]:
    """(nip angle, neutral angle) [rad] from a slip profile over the ascending roll angle: the upstream ends of the
    zones adjacent to the gap where the slip is ≥ −fraction·v_roll and ≥ 0 (linear interpolation)."""
    return (_zone_edge(roll_angle, slip, -fraction * v_roll), _zone_edge(roll_angle, slip, 0.0))


def kinematic_nip_angle(roll_angle, rho, rho_gap: float, gap: float, d_roll: float) -> float:
    """The roll angle [rad] where powder moving with the rolls would carry the gap's mass flow.

    Between the rolls at roll angle θ the section is h(θ) = S + D(1 − cos θ) high; powder that sticks to the rolls
    moves axially at ω_R R cos θ, so a no-slip zone carries ρ(θ) h(θ) cos θ ω_R R per unit width, and mass
    conservation (steady, ∂ρ/∂t = 0) asks ρ(θ) h(θ) cos θ = ρ_gap S.  Upstream of the angle where this holds the
    roll carries more than the gap passes, so the powder must slip: it is the kinematic upper bound of a nip angle
    for a given density profile ρ(θ) (Johanson's α obeys it with ρ = ρ_α, the powder uncompacted until α).
    ``rho`` over the ascending ``roll_angle``; the most upstream angle where ρ h cos θ ≤ ρ_gap S (ρ h cos θ grows
    upstream: h grows faster than the slip region compacts), linearly interpolated; the largest angle if it holds
    there, 0 if it never holds."""
    th = np.asarray(roll_angle, float)
    q = np.asarray(rho, float) * (gap + d_roll * (1.0 - np.cos(th))) * np.cos(th) - rho_gap * gap
    for i in range(len(th) - 1, -1, -1):
        if q[i] <= 0.0:
            if i == len(th) - 1:
                return float(th[-1])
            return float(th[i] + (0.0 - q[i]) * (th[i + 1] - th[i]) / (q[i + 1] - q[i]))
    return 0.0


class NipProbe:
    def __init__(self, flow, nx: int = 21, na: int = 25, nip_slip_fraction: float = 0.05,
                 ab_offset: float = AB_OFFSET):
        import dolfinx
        import ufl

        self.flow = flow
        geo = flow.geo
        self.geo = geo
        R = geo.radius
        eps_w = 1e-7 * geo.w_roll
        self.x = np.linspace(-0.5 * geo.w_roll + eps_w, 0.5 * geo.w_roll - eps_w, nx)
        z_lo = max(geo.z_in, geo.z_meet)
        self.theta_max = float(np.arcsin(min((geo.z_gap - z_lo) / R, 1.0)))
        self.roll_angle = np.linspace(0.0, self.theta_max, na)
        self.f_nip = nip_slip_fraction
        self.x_A = -0.5 * geo.w_roll + ab_offset
        self.x_B = 0.5 * geo.w_roll - ab_offset
        inset = 1e-4 * geo.gap
        # the upstream end: the inset point must stay downstream of the inlet plane (z ≥ z_lo + inset), else it falls
        # outside the mesh on an inlet that lies on the rolls at a large angle (45° on the tiny geometry)
        th_hi = min(self.theta_max * (1 - 1e-5),
                    float(np.arcsin(min((geo.z_gap - z_lo - 2 * inset) / (R + inset), 1.0))))
        th = np.clip(self.roll_angle, 1e-6 * self.theta_max, th_hi)
        pts = {}
        for side, name in ((1, "upper"), (-1, "lower")):
            xs = np.concatenate([self.x, [self.x_A, self.x_B]])
            X, T = np.meshgrid(xs, th, indexing="xy")           # (na, nx+2)
            Y = side * (geo.y_axis - (R + inset) * np.cos(T))
            Z = geo.z_gap - (R + inset) * np.sin(T)
            pts[name] = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
        self.samplers = {k: PointSampler(flow.mesh, v, f"roll {k} sample") for k, v in pts.items()}
        self.pts = pts
        zg = geo.z_gap - 1e-4 * geo.gap
        gp = np.column_stack([np.concatenate([self.x, [self.x_A, self.x_B]]), np.zeros(nx + 2), np.full(nx + 2, zg)])
        self.gap_sampler = PointSampler(flow.mesh, gp, "gap sample")
        # mid-plane y = 0 over (θ, x) (axial velocity, density) and the inlet plane over (y, x) (for the figures)
        X, T = np.meshgrid(self.x, th, indexing="xy")
        Zm = np.clip(geo.z_gap - R * np.sin(T), geo.z_in + 1e-4 * geo.gap, geo.z_gap - 1e-4 * geo.gap)
        self.mid_sampler = PointSampler(flow.mesh, np.column_stack([X.ravel(), 0 * X.ravel(), Zm.ravel()]), "mid")
        h_in = float(geo.half_height(geo.z_in)) * (1 - 1e-6)
        self.y_inlet = np.linspace(-h_in, h_in, 13)
        Xi, Yi = np.meshgrid(self.x, self.y_inlet, indexing="xy")
        zi = geo.z_in + 1e-6 * geo.gap
        self.inlet_sampler = PointSampler(flow.mesh, np.column_stack([Xi.ravel(), Yi.ravel(), np.full(Xi.size, zi)]),
                                          "inlet")
        # lumped L2 projection of −σ_nn of each roll onto P1
        Q = flow.Q
        w = ufl.TestFunction(Q)
        self._lump = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(w * flow.dx))
        self._lump.ghostUpdate(addv=_add(), mode=_rev())
        sig = flow.sigma(flow.u)
        self.p_fun, self._p_forms = {}, {}
        for name in ("upper", "lower"):
            n = flow.normals[f"{name}_roll"]
            self.p_fun[name] = dolfinx.fem.Function(Q, name=f"pressure_{name}_roll")
            self._p_forms[name] = dolfinx.fem.form(-ufl.dot(n, ufl.dot(sig, n)) * w * flow.dx)
        # force and torque per roll
        T = flow.tags
        x = flow.x_ufl
        self._ft_forms = {}
        mu = flow.s.roll_friction
        for side, name in ((1, "upper"), (-1, "lower")):
            key = f"{name}_roll"
            n, vw, pn = flow.normals[key], flow.wall_speed[key], flow.pn_lag[key]
            p = -ufl.dot(n, ufl.dot(sig, n))
            sl = flow.u - vw
            st = sl - ufl.dot(sl, n) * n
            tau = -mu * pn * st / ufl.sqrt(ufl.dot(st, st) + flow.v0 ** 2)
            f = p * n - tau
            r = ufl.as_vector((0.0, x[1] - side * geo.y_axis, x[2] - geo.z_gap))
            torque = ufl.cross(r, f)[0]
            ds = flow.ds(T[key])
            self._ft_forms[name] = [dolfinx.fem.form(f[i] * ds) for i in range(3)] + [dolfinx.fem.form(torque * ds)]

    def _project(self, name):
        import dolfinx
        b = dolfinx.fem.petsc.assemble_vector(self._p_forms[name])
        b.ghostUpdate(addv=_add(), mode=_rev())
        f = self.p_fun[name]
        f.x.petsc_vec.pointwiseDivide(b, self._lump)
        f.x.scatter_forward()
        b.destroy()
        return f

    def sample(self) -> dict:
        """All outputs of the current state (numpy arrays/floats, the same on every rank)."""
        import dolfinx
        fl, geo = self.flow, self.geo
        nx, na = len(self.x), len(self.roll_angle)
        out = {}
        slips = {}
        for side, name in ((1, "upper"), (-1, "lower")):
            p = self.samplers[name](self._project(name)).reshape(na, nx + 2)
            out[f"pressure_{name}"] = p[:, :nx]
            out[f"pressure_{name}_AB"] = p[:, nx:]
            u = self.samplers[name](fl.u).reshape(na, nx + 2, 3)
            P = self.pts[name].reshape(na, nx + 2, 3)
            om = np.array([-side * fl.s.omega_roll, 0.0, 0.0])
            r = P - np.array([0.0, side * geo.y_axis, geo.z_gap])
            vr = np.cross(om, r)
            t = vr / np.linalg.norm(vr, axis=-1)[..., None]
            slips[name] = np.sum((u - vr) * t, axis=-1)          # (na, nx+2)
            F = [fl.comm.allreduce(dolfinx.fem.assemble_scalar(f)) for f in self._ft_forms[name]]
            out[f"force_{name}"] = np.array(F[:3])
            out[f"torque_{name}"] = float(F[3])
        um = self.mid_sampler(fl.u).reshape(na, nx, 3)
        out["velocity_z_mid"] = um[..., 2]
        out["density_mid"] = self.mid_sampler(fl.rho).reshape(na, nx)
        out["inlet_velocity_z"] = self.inlet_sampler(fl.u).reshape(len(self.y_inlet), nx, 3)[..., 2]
        rho = self.gap_sampler(fl.rho)
        out["density_gap"] = rho[:nx]
        pm = 0.5 * (out["pressure_upper_AB"] + out["pressure_lower_AB"])
        out["pressure_A"], out["pressure_B"] = float(np.max(pm[:, 0])), float(np.max(pm[:, 1]))
        out["density_A"], out["density_B"] = float(rho[nx]), float(rho[nx + 1])
        # nip / neutral angle on the centre line (interpolate the slip to x = 0)
        vR = fl.v_roll
        nips, neutrals = [], []
        for name in ("upper", "lower"):
            s0 = np.array([np.interp(0.0, self.x, row) for row in slips[name][:, :nx]])
            nip, neutral = nip_angle_from_slip(self.roll_angle, s0, vR, self.f_nip)
            nips.append(nip)
            neutrals.append(neutral)
        out["nip_angle"] = float(np.mean(nips))
        out["neutral_angle"] = float(np.mean(neutrals))
        # slip on the centre line over the roll angle (ascending θ), mean of both rolls [m/s]: averaging it over a
        # period before taking the −f v_R crossing gives a steadier nip angle than the per-step crossing
        out["slip_centre"] = 0.5 * sum(np.array([np.interp(0.0, self.x, row) for row in slips[k][:, :nx]])
                                       for k in ("upper", "lower"))
        out["slip_upper"] = slips["upper"][:, :nx]
        out["peak_pressure"] = float(max(np.max(out["pressure_upper"]), np.max(out["pressure_lower"])))
        return out


def _add():
    from petsc4py import PETSc
    return PETSc.InsertMode.ADD


def _rev():
    from petsc4py import PETSc
    return PETSc.ScatterMode.REVERSE
