"""Weak forms of the nip flow (docs/fem-flow.md, "Momentum" and "Mass"); SI units, ρ the relative density (−).

Momentum (quasi-static, inertia neglected), for all v with v = 0 where u is prescribed:

    ∫ σ(u, ρ) : ∇ˢv dx + Σ_walls ∫ κ (u·n)(v·n) ds + Σ_walls ∫ μ p_n s·v / sqrt(|s|² + v_0²) ds = 0,
    s = (I − n⊗n)(u − v_w),   p_n = max(−n·σ(u_lag)·n, 0) (lagged),   κ = γ B / (ε̇_ref h),

n the exact normal of each wall (roll cylinders, seal and chamber planes), v_w = ω × (x − x_axis) on the rolls and
0 elsewhere.  Mass (BDF2 or backward Euler, SUPG, conservative form integrated by parts so that the walls carry no
mass flux; the inflow ρ = ρ_in is imposed weakly, upwind):

    ∫ [δρ w − ρ u*·∇w] dx + ∫_out ρ u*·n w ds + ∫_in ρ_in u*·n w ds + ∫ τ (u*·∇w) [δρ + ∇·(ρu*)] dx = 0,
    δρ = (a0 ρ + a1 ρ_n + a2 ρ_{n−1}) / Δt,   τ = ((2/Δt)² + (2|u*|/h)²)^(−1/2).
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Wall", "walls", "wall_penalty", "wall_friction", "momentum_form", "density_forms"]


@dataclass(frozen=True)
class Wall:
    name: str            # facet tag name (meshes.nip_mesh.TAGS)
    n: object            # UFL outward unit normal
    v_w: object          # UFL wall velocity [m/s]
    mu: float            # Coulomb friction coefficient


def walls(x, geo, s, chamber: bool) -> list[Wall]:
    """The rolls (upper side +1, lower −1), the seals at x = ∓w_R/2 and, with ``chamber``, the chamber walls."""
    import ufl

    def roll_normal(side):
        r = ufl.as_vector((0.0, side * geo.y_axis - x[1], geo.z_gap - x[2]))
        return r / ufl.sqrt(ufl.dot(r, r))

    def roll_velocity(side):
        # ω = (−side ω_R, 0, 0): the surface of either roll moves with +z at the gap
        om = ufl.as_vector((-side * s.omega_roll, 0.0, 0.0))
        return ufl.cross(om, ufl.as_vector((0.0, x[1] - side * geo.y_axis, x[2] - geo.z_gap)))

    zero = ufl.as_vector((0.0, 0.0, 0.0))
    ex, ey = ufl.as_vector((1.0, 0.0, 0.0)), ufl.as_vector((0.0, 1.0, 0.0))
    out = [Wall("upper_roll", roll_normal(+1), roll_velocity(+1), s.roll_friction),
           Wall("lower_roll", roll_normal(-1), roll_velocity(-1), s.roll_friction),
           Wall("left_seal", -ex, zero, s.seal_friction), Wall("right_seal", ex, zero, s.seal_friction)]
    if chamber:     # y = ±H: sign(y) picks the side
        out.append(Wall("chamber_walls", ufl.sign(x[1]) * ey, zero, s.chamber_friction))
    return out


def normal_pressure(sigma_lag, n):
    """p_n = max(−n·σ·n, 0), the contact pressure on a wall [Pa]."""
    import ufl
    return ufl.max_value(-ufl.dot(n, ufl.dot(sigma_lag, n)), 0.0)


def wall_penalty(u, v, n, kappa):
    """κ (u·n)(v·n): no flow through the wall, by penalty."""
    import ufl
    return kappa * ufl.dot(u, n) * ufl.dot(v, n)


def wall_friction(u, v, wall: Wall, p_n, v0):
    """μ p_n s·v / sqrt(|s|² + v_0²), s = (I − n⊗n)(u − v_w): regularised Coulomb friction against the wall."""
    import ufl
    slip = u - wall.v_w
    s = slip - ufl.dot(slip, wall.n) * wall.n
    return wall.mu * p_n * ufl.dot(s, v) / ufl.sqrt(ufl.dot(s, s) + v0 ** 2)


def momentum_form(sigma, u, v, u_lag, wall_list, kappa, v0, dx, ds, tags):
    """The momentum residual F(u; v) and the lagged contact pressure p_n of each wall (by name)."""
    import ufl
    F = ufl.inner(sigma(u), ufl.sym(ufl.grad(v))) * dx
    sigma_lag = sigma(u_lag)
    p_n = {}
    for w in wall_list:
        p_n[w.name] = normal_pressure(sigma_lag, w.n)
        F += wall_penalty(u, v, w.n, kappa) * ds(tags[w.name])
        if w.mu > 0:
            F += wall_friction(u, v, w, p_n[w.name], v0) * ds(tags[w.name])
    return F, p_n


def density_forms(Q, u_star, rho_n, rho_nm1, bdf, dt, rho_in, h, dx, ds, tags):
    """Bilinear and linear form (a, L) of the density step; ``bdf`` = (a0, a1, a2), ``u_star`` the advecting
    velocity."""
    import ufl
    rho, w = ufl.TrialFunction(Q), ufl.TestFunction(Q)
    n = ufl.FacetNormal(Q.mesh)
    a0, a1, a2 = bdf
    tau = 1.0 / ufl.sqrt((2.0 / dt) ** 2 + (2.0 * ufl.sqrt(ufl.dot(u_star, u_star) + 1e-30) / h) ** 2)
    w_supg = w + tau * ufl.dot(u_star, ufl.grad(w))
    a = (a0 * rho / dt * w - rho * ufl.dot(u_star, ufl.grad(w))) * dx
    a += rho * ufl.dot(u_star, n) * w * ds(tags["outlet"])
    a += tau * ufl.dot(u_star, ufl.grad(w)) * (a0 * rho / dt + ufl.div(rho * u_star)) * dx
    L = (-(a1 * rho_n + a2 * rho_nm1) / dt * w_supg * dx
         - rho_in * ufl.dot(u_star, n) * w * ds(tags["inlet"]))
    return a, L
