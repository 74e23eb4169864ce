"""Screw flight of finite axial thickness: exact distance to a thick helicoidal band, by a 1-D search in the helix
parameter.

Wall frame: axis a through the origin, φ measured from u towards v, cylindrical (ρ, φ, z). The flight is the solid
swept by the meridian rectangle [R_S, R_B] x [−t/2, t/2] along the centre helix z_h(ψ) = z_ref + λ ψ,
ψ ∈ [ψ_s, ψ_e], λ = ±pitch/(2π) (+: right-handed). It has two helicoidal flanks, the outer rim face ρ = R_B and the
inner face ρ = R_S (normally buried in the shaft), four helical edges and two radial end faces.

For a point P = (ρ, φ, z) the squared distance to the cross-section at angle ψ is, minimising over s ∈ [R_S, R_B] and
ζ ∈ [−t/2, t/2] in closed form (Δ = ψ − φ, u = z − z_h(ψ)):
    s* = clamp(ρ cos Δ, R_S, R_B),  ζ* = clamp(u, −t/2, t/2),  e = u − ζ*,
    f(ψ) = D²(ψ) = ρ² + s*² − 2 ρ s* cos Δ + e²,
    f'(ψ) = 2 ρ s* sin Δ − 2 λ e       (envelope theorem; f is C¹),
    f''(ψ) = 2 ρ s* cos Δ − 2 ρ² sin² Δ [s* not clamped] + 2 λ² [|u| > t/2].
The distance to the solid is min_ψ sqrt(f(ψ)); flanks, rim, edges and end faces all come out of this one expression
(the end faces are the cross-sections at ψ_s, ψ_e, i.e. the window bounds). A window is skipped when the axial gap
from z to its band, |z − z_h(c)| − |λ| π/2 − t/2, already exceeds the sphere radius (contacts) or the best distance. The minimum is searched near the turns
ψ = φ + 2πk that bracket the point axially (k0 = round((ψ_c − φ)/2π), ψ_c = (z − z_ref)/λ, and its neighbour on the
other side), each in the window |Δ| <= π/2, by Newton's method (bracketed Newton-bisection on f' as a fallback), started from the
linearised solution Δ0 = λ e0 / (ρ s + λ²), to a step below 1e-12 rad (2e-14 m at the blade tip). A centre inside the blade gets a negative distance: minus the depth to
the nearest face, with the flank depth to first order, (t/2 − |u|) ρ / sqrt(ρ² + λ²).
Lengths in m, angles in rad.
"""
import math

from numba import njit

__all__ = ["helicoid_contacts", "helicoid_distance", "helicoid_turn_min"]

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _fprime(RS, RB, th, lam, zr, rho, phi, z, psi, second):
    d = psi - phi
    cd = math.cos(d)
    sd = math.sin(d)
    s = rho * cd
    free_s = True
    if s < RS:
        s = RS
        free_s = False
    elif s > RB:
        s = RB
        free_s = False
    u = z - zr - lam * psi
    if u > th:
        e = u - th
        free_u = False
    elif u < -th:
        e = u + th
        free_u = False
    else:
        e = 0.0
        free_u = True
    g = 2.0 * rho * s * sd - 2.0 * lam * e
    h = 0.0
    if second:
        h = 2.0 * rho * s * cd
        if free_s:
            h -= 2.0 * rho * rho * sd * sd
        if not free_u:
            h += 2.0 * lam * lam
    return g, h


@njit(cache=True)
def _fgh(RS, RB, th, lam, zr, rho, phi, z, psi):
    """(f, f', f'') at ψ."""
    d = psi - phi
    cd = math.cos(d)
    sd = math.sin(d)
    s = rho * cd
    h = 0.0
    if s < RS:
        s = RS
    elif s > RB:
        s = RB
    else:
        h = -2.0 * rho * rho * sd * sd
    u = z - zr - lam * psi
    if u > th:
        e = u - th
        h += 2.0 * lam * lam
    elif u < -th:
        e = u + th
        h += 2.0 * lam * lam
    else:
        e = 0.0
    f = max(rho * rho + s * s - 2.0 * rho * s * cd, 0.0) + e * e
    return f, 2.0 * rho * s * sd - 2.0 * lam * e, h + 2.0 * rho * s * cd


@njit(cache=True)
def _f(RS, RB, th, lam, zr, rho, phi, z, psi):
    d = psi - phi
    cd = math.cos(d)
    s = min(max(rho * cd, RS), RB)
    u = z - zr - lam * psi
    e = u - min(max(u, -th), th)
    return max(rho * rho + s * s - 2.0 * rho * s * cd, 0.0) + e * e


@njit(cache=True)
def helicoid_turn_min(RS, RB, th, lam, zr, rho, phi, z, lo, hi, x0):
    """ψ* minimising f over [lo, hi], and f(ψ*): Newton from x0; bracketed Newton-bisection if it leaves."""
    x = min(max(x0, lo), hi)
    for _ in range(8):
        f, g, h = _fgh(RS, RB, th, lam, zr, rho, phi, z, x)
        if h <= 0.0:
            break
        step = -g / h
        if abs(step) <= 1e-12:
            return x, f
        xn = x + step
        if xn < lo or xn > hi:
            break
        x = xn
    return _bracketed_min(RS, RB, th, lam, zr, rho, phi, z, lo, hi, x)


@njit(cache=True)
def _bracketed_min(RS, RB, th, lam, zr, rho, phi, z, lo, hi, x0):
    """Safeguarded Newton-bisection on f' over [lo, hi] (end minima included)."""
    ga, _ = _fprime(RS, RB, th, lam, zr, rho, phi, z, lo, False)
    gb, _ = _fprime(RS, RB, th, lam, zr, rho, phi, z, hi, False)
    if ga >= 0.0 and gb <= 0.0:
        fa = _f(RS, RB, th, lam, zr, rho, phi, z, lo)
        fb = _f(RS, RB, th, lam, zr, rho, phi, z, hi)
        if fa <= fb:
            return lo, fa
        return hi, fb
    if ga >= 0.0:
        return lo, _f(RS, RB, th, lam, zr, rho, phi, z, lo)
    if gb <= 0.0:
        return hi, _f(RS, RB, th, lam, zr, rho, phi, z, hi)
    a = lo
    b = hi
    x = x0
    if not (a < x < b):
        x = 0.5 * (a + b)
    for _ in range(80):
        g, h = _fprime(RS, RB, th, lam, zr, rho, phi, z, x, True)
        if g > 0.0:
            b = x
        elif g < 0.0:
            a = x
        else:
            break
        if h > 0.0:
            step = -g / h
            if abs(step) <= 1e-12:
                x = min(max(x + step, lo), hi)
                break
            xn = x + step
            if not (a < xn < b):
                xn = 0.5 * (a + b)
        else:
            xn = 0.5 * (a + b)
        if b - a <= 1e-12:
            break
        x = xn
    return x, _f(RS, RB, th, lam, zr, rho, phi, z, x)


@njit(cache=True)
def _inside_depth(RS, RB, th, lam, ps, pe, zr, rho, phi, z, x, y):
    """If (ρ, φ, z) lies inside the blade: (depth > 0, local normal of the nearest face); else depth −1."""
    if rho < RS or rho > RB:
        return -1.0, 0.0, 0.0, 0.0
    psic = (z - zr) / lam
    k0 = math.floor((psic - phi) / _TWO_PI + 0.5)
    psi = phi + _TWO_PI * k0
    if psi < ps or psi > pe:
        return -1.0, 0.0, 0.0, 0.0
    u = z - zr - lam * psi
    if abs(u) > th:
        return -1.0, 0.0, 0.0, 0.0
    ex = x / rho
    ey = y / rho
    best = RB - rho
    nx, ny, nz = ex, ey, 0.0
    if rho - RS < best:
        best = rho - RS
        nx, ny, nz = -ex, -ey, 0.0
    gn = math.sqrt(rho * rho + lam * lam)
    # flank normal ∝ e_z − (λ/ρ) e_φ, e_φ = (−ey, ex, 0)
    fx = lam / gn * ey
    fy = -lam / gn * ex
    fz = rho / gn
    dup = (th - u) * rho / gn
    if dup < best:
        best = dup
        nx, ny, nz = fx, fy, fz
    dlo = (th + u) * rho / gn
    if dlo < best:
        best = dlo
        nx, ny, nz = -fx, -fy, -fz
    de = rho * math.sin(min(psi - ps, 0.5 * math.pi))
    if de < best:
        best = de
        nx, ny, nz = ey, -ex, 0.0
    de = rho * math.sin(min(pe - psi, 0.5 * math.pi))
    if de < best:
        best = de
        nx, ny, nz = -ey, ex, 0.0
    return best, nx, ny, nz


@njit(cache=True)
def _candidates(lam, ps, pe, zr, phi, z):
    """Centres of the (up to 3) search windows: the bracketing turns, and the flight end if beyond it."""
    psic = (z - zr) / lam
    k0 = math.floor((psic - phi) / _TWO_PI + 0.5)
    c0 = phi + _TWO_PI * k0
    c1 = c0 + _TWO_PI if psic > c0 else c0 - _TWO_PI
    c2 = c0
    n = 2
    if psic > pe:
        c2 = pe
        n = 3
    elif psic < ps:
        c2 = ps
        n = 3
    return n, c0, c1, c2


@njit(cache=True)
def _window_bound(th, lam, zr, z, c):
    """Lower bound of the distance to the blade part in the window |ψ − c| <= π/2: axial gap to its z-range."""
    return max(abs(z - zr - lam * c) - abs(lam) * 0.5 * math.pi - th, 0.0)


@njit(cache=True)
def _window_min(RS, RB, th, lam, ps, pe, zr, rho, phi, z, c, cutoff):
    lo = max(c - 0.5 * math.pi, ps)
    hi = min(c + 0.5 * math.pi, pe)
    if lo > hi or _window_bound(th, lam, zr, z, c) >= cutoff:
        return False, 0.0, math.inf
    s = min(max(rho, RS), RB)
    u = z - zr - lam * c
    e0 = u - min(max(u, -th), th)
    x0 = c + lam * e0 / (rho * s + lam * lam) if rho > 0.0 else c
    psi, f = helicoid_turn_min(RS, RB, th, lam, zr, rho, phi, z, lo, hi, x0)
    return True, psi, f


@njit(cache=True)
def helicoid_distance(par, x, y, z):
    """Signed distance (m) from the local point (x, y, z) to the flight (negative inside)."""
    RS = par[0]
    RB = par[1]
    th = par[2]
    lam = par[3]
    ps = par[4]
    pe = par[5]
    zr = par[6]
    rho = math.sqrt(x * x + y * y)
    phi = math.atan2(y, x)
    depth, nx, ny, nz = _inside_depth(RS, RB, th, lam, ps, pe, zr, rho, phi, z, x, y)
    if depth >= 0.0:
        return -depth
    n, c0, c1, c2 = _candidates(lam, ps, pe, zr, phi, z)
    best = math.inf
    for j in range(n):
        c = c0 if j == 0 else (c1 if j == 1 else c2)
        ok, psi, f = _window_min(RS, RB, th, lam, ps, pe, zr, rho, phi, z, c, math.sqrt(best))
        if ok and f < best:
            best = f
    return math.sqrt(best)


@njit(cache=True)
def helicoid_contacts(par, x, y, z, r, out_overlap, out_normal, out_key):
    """Contacts (local normals) of the sphere (centre (x, y, z), radius r) with the flight; returns their number.

    Key 0: normal with a non-negative axial component, key 1: negative (one contact per side of the blade).
    """
    RS = par[0]
    RB = par[1]
    th = par[2]
    lam = par[3]
    ps = par[4]
    pe = par[5]
    zr = par[6]
    cap = out_overlap.shape[0]
    if cap == 0:
        return 0
    rho = math.sqrt(x * x + y * y)
    phi = math.atan2(y, x)
    if not (rho < math.inf and abs(z) < math.inf):
        return 0
    depth, nx, ny, nz = _inside_depth(RS, RB, th, lam, ps, pe, zr, rho, phi, z, x, y)
    if depth >= 0.0:
        out_overlap[0] = r + depth
        out_normal[0, 0] = nx
        out_normal[0, 1] = ny
        out_normal[0, 2] = nz
        out_key[0] = 0 if nz >= 0.0 else 1
        return 1
    n, c0, c1, c2 = _candidates(lam, ps, pe, zr, phi, z)
    m = 0
    r2 = r * r
    psi_a = math.nan   # ψ* already reported (the end window may overlap a turn window: no duplicate)
    psi_b = math.nan
    for j in range(n):
        c = c0 if j == 0 else (c1 if j == 1 else c2)
        ok, psi, f = _window_min(RS, RB, th, lam, ps, pe, zr, rho, phi, z, c, r)
        if not ok or not (f < r2) or abs(psi - psi_a) < 1e-9 or abs(psi - psi_b) < 1e-9:
            continue
        if math.isnan(psi_a):
            psi_a = psi
        else:
            psi_b = psi
        # nearest point of the cross-section at psi
        d = math.sqrt(f)
        cp = math.cos(psi)
        sp = math.sin(psi)
        s = min(max(rho * math.cos(psi - phi), RS), RB)
        u = z - zr - lam * psi
        zeta = min(max(u, -th), th)
        qx = s * cp
        qy = s * sp
        qz = zr + lam * psi + zeta
        if d > 0.0:
            ux = (x - qx) / d
            uy = (y - qy) / d
            uz = (z - qz) / d
        else:
            ux, uy, uz = 0.0, 0.0, 1.0
        key = 0 if uz >= 0.0 else 1
        if m < cap:
            out_overlap[m] = r - d
            out_normal[m, 0] = ux
            out_normal[m, 1] = uy
            out_normal[m, 2] = uz
            out_key[m] = key
            m += 1
        else:
            # keep the deepest
            imin = 0
            for i in range(1, cap):
                if out_overlap[i] < out_overlap[imin]:
                    imin = i
            if r - d > out_overlap[imin]:
                out_overlap[imin] = r - d
                out_normal[imin, 0] = ux
                out_normal[imin, 1] = uy
                out_normal[imin, 2] = uz
                out_key[imin] = key
    return m
