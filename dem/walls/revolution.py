"""Surface of revolution of a straight meridian segment: finite cylinder (inner casing or outer shaft), cone /
hopper frustum, disc and annulus.

In the wall frame a point has meridian coordinates (ρ, z) = (sqrt(x² + y²), z). The surface is the segment from
(ρ0, z0) to (ρ1, z1) swept about the axis a. Because every point of the surface at height z' and radius ρ' lies on a
circle about a, the nearest surface point of p lies in p's meridian half-plane, so the exact 3-D distance (m) is the
2-D distance to the segment:
    τ = clamp(((ρ − ρ0) dρ + (z − z0) dz) / L², 0, 1),  q = (ρ0, z0) + τ (dρ, dz),  d = |(ρ, z) − q|,
with the rims (τ = 0, 1) giving the edge circles. The normal is n = n_ρ e_ρ + n_z a. Two-sided thin shell; the side
sign s = ±1 only orients the normal (s (dz, −dρ)/L) when the centre lies exactly on the surface.

Sector (angular extent φ ∈ [φ_lo, φ_lo + span], φ from u towards v; e.g. the casing with the hopper window cut out):
inside the extent nothing changes; outside it the nearest point lies on the boundary meridian closest in angle
(|p − q|² = ρ² + ρ'² − 2ρρ' cos(φ − φ') + (z − z')² grows with |φ − φ'| for every point (ρ', z') of the segment), a
straight 3-D segment, so d is a point–segment distance. span >= 2π: full surface of revolution.
"""
import math

from numba import njit

__all__ = ["revolution_closest"]


@njit(cache=True, inline="always")
def revolution_closest(r0, z0, r1, z1, side, phlo, span, x, y, z):
    """(d, nx, ny, nz) for the point (x, y, z) in the wall frame."""
    if span < 2.0 * math.pi:
        phi = math.atan2(y, x)
        dphi = (phi - phlo) % (2.0 * math.pi)
        if dphi > span:
            # boundary meridian closest in angle: φ_lo (angular distance 2π − dphi) or φ_lo + span (dphi − span)
            pb = phlo if (2.0 * math.pi - dphi) <= (dphi - span) else phlo + span
            cb = math.cos(pb)
            sb = math.sin(pb)
            ax, ay, az = r0 * cb, r0 * sb, z0
            ex, ey, ez = (r1 - r0) * cb, (r1 - r0) * sb, z1 - z0
            t = ((x - ax) * ex + (y - ay) * ey + (z - az) * ez) / (ex * ex + ey * ey + ez * ez)
            t = min(max(t, 0.0), 1.0)
            dx = x - ax - t * ex
            dy = y - ay - t * ey
            dz = z - az - t * ez
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            if d > 0.0:
                return d, dx / d, dy / d, dz / d
    rho = math.sqrt(x * x + y * y)
    if rho > 0.0:
        ex = x / rho
        ey = y / rho
    else:
        ex = 1.0
        ey = 0.0
    dr = r1 - r0
    dz = z1 - z0
    L2 = dr * dr + dz * dz
    tau = ((rho - r0) * dr + (z - z0) * dz) / L2
    tau = min(max(tau, 0.0), 1.0)
    er = rho - (r0 + tau * dr)
    ez = z - (z0 + tau * dz)
    d = math.sqrt(er * er + ez * ez)
    if d == 0.0:
        L = math.sqrt(L2)
        nr = side * dz / L
        nz = -side * dr / L
    else:
        nr = er / d
        nz = ez / d
    return d, nr * ex, nr * ey, nz
