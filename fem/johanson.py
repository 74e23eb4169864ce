"""Johanson (1965) rolling theory: a 1-D baseline for the roll pressure of the FEM nip model.

Source: J. R. Johanson, "A rolling theory for granular solids", J. Appl. Mech. 32 (1965) 842-848; the written form
used here is the standard one of Bindhumadhavan, Seville, Adams, Greenwood & Fitzpatrick, Chem. Eng. Sci. 60 (2005)
3891-3897 (their eqs. 1-4) and Reynolds, Ingale, Roberts, Kothari & Gururajan, Powder Technol. 197 (2010) 313-327.
Derivations and assumptions: docs/johanson.md.

Symbols (SI): roll diameter D_roll (m), gap S (m, the distance between the roll surfaces at the line of centres),
roll width W (m), roll angle theta (rad) measured from the line of centres (theta = 0 at the gap), vertical coordinate
x pointing down towards the gap (dx = -(D_roll/2) cos(theta) d theta). Powder: compressibility K (p ~ rho^K in
uniaxial compaction), effective angle of internal friction delta (rad), wall (roll) friction angle phi_w (rad).
Pressures sigma are the mean normal stress on the roll surface (Pa, compression positive).

Slip region (theta > alpha; Jenike-Shield plastic flow with the powder slipping on the rolls), Johanson's eq.:

    (d sigma/dx)_slip = 4 sigma (pi/2 - theta - nu) tan(delta)
                        / ( (D_roll/2) (1 + S/D_roll - cos theta) [cot(A - mu) - cot(A + mu)] )          (J1)
    A = (theta + nu + pi/2)/2,  mu = pi/4 - delta/2,  nu = (pi - arcsin(sin phi_w / sin delta) - phi_w)/2.

Nip region (theta < alpha; the powder moves with the roll surface and is compressed as the gap closes). Mass per
roll-angle increment ~ rho (S + D_roll (1 - cos theta)) cos theta; with sigma ~ rho^K:

    sigma(theta) = sigma_alpha [ (1 + S/D - cos alpha) cos alpha / ((1 + S/D - cos theta) cos theta) ]^K      (J2)
    (d sigma/dx)_nip = K sigma (2 cos theta - 1 - S/D) tan(theta)
                       / ( (D_roll/2) (1 + S/D - cos theta) cos theta )                                  (J3)

Nip angle alpha: the angle where (J1) and (J3) are equal (sigma cancels; unique root in (0, pi/2 - nu)).
Peak pressure (J2 at theta = 0): sigma_max = sigma_alpha [ (1 + S/D - cos alpha) cos alpha / (S/D) ]^K.       (J4)
Roll separating force and torque per roll (nip region, Johanson's force and torque factors):

    F = W (D_roll/2) int_0^alpha sigma cos(theta) d theta = sigma_max W D_roll F_f / 2                         (J5)
    T = W (D_roll/2)^2 int_0^alpha sigma sin(theta) d theta = sigma_max W D_roll^2 T_f / 4                     (J6)

(J6) is Johanson's estimate: the roll must carry by friction the vertical component of the normal pressure.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from fem.dpc import dpc_parameters, load_table
from fem.material.die import density_at_axial_stress, die_compaction_curve

__all__ = [
    "JohansonInputError",
    "JohansonResult",
    "johanson_nu",
    "slip_gradient",
    "nip_gradient",
    "nip_angle",
    "nip_pressure",
    "nip_density",
    "slip_pressure",
    "roll_force_torque",
    "johanson_rolling",
    "wall_friction_angle",
    "delta_from_beta",
    "K_from_die_curve",
    "johanson_inputs_from_dpc",
    "johanson_for_dpc",
]


class JohansonInputError(ValueError):
    """Bad input to the Johanson model (names the parameter, the value and what is allowed)."""


def _check(name, value, lo=None, hi=None, lo_open=True, hi_open=True):
    v = float(value)
    ok = np.isfinite(v)
    if ok and lo is not None:
        ok = v > lo if lo_open else v >= lo
    if ok and hi is not None:
        ok = v < hi if hi_open else v <= hi
    if not ok:
        rng = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise JohansonInputError(f"{name} = {value!r}: must be finite and in {rng}")
    return v


@lru_cache(maxsize=8)
def _gauss(n: int):
    """Gauss-Legendre nodes and weights on [-1, 1] (cached: numpy recomputes them on every call)."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _geometry(D_roll, S):
    D = _check("D_roll", D_roll, 0.0, None)
    s = _check("S", S, 0.0, D)
    return D, s / D


def johanson_nu(delta: float, phi_w: float) -> float:
    """nu = (pi - arcsin(sin phi_w / sin delta) - phi_w) / 2 (rad), Johanson (1965); needs 0 <= phi_w <= delta."""
    delta = _check("delta", delta, 0.0, np.pi / 2)
    phi_w = _check("phi_w", phi_w, 0.0, delta, lo_open=False, hi_open=False)
    return 0.5 * (np.pi - np.arcsin(np.sin(phi_w) / np.sin(delta)) - phi_w)


def slip_gradient(theta, delta: float, phi_w: float, D_roll: float, S: float) -> np.ndarray:
    """(d sigma/dx)/sigma in the slip region, 1/m (eq. J1)."""
    D, s = _geometry(D_roll, S)
    nu = johanson_nu(delta, phi_w)
    th = np.asarray(theta, float)
    A = 0.5 * (th + nu + 0.5 * np.pi)
    mu = 0.25 * np.pi - 0.5 * delta
    cot = lambda z: np.cos(z) / np.sin(z)  # noqa: E731
    return 4.0 * (0.5 * np.pi - th - nu) * np.tan(delta) / (0.5 * D * (1.0 + s - np.cos(th))
                                                             * (cot(A - mu) - cot(A + mu)))


def nip_gradient(theta, K: float, D_roll: float, S: float) -> np.ndarray:
    """(d sigma/dx)/sigma in the nip region, 1/m (eq. J3)."""
    D, s = _geometry(D_roll, S)
    K = _check("K", K, 0.0, None, lo_open=False)
    th = np.asarray(theta, float)
    return K * (2.0 * np.cos(th) - 1.0 - s) * np.tan(th) / (0.5 * D * (1.0 + s - np.cos(th)) * np.cos(th))


def nip_angle(K: float, delta: float, phi_w: float, D_roll: float, S: float) -> float:
    """Nip angle alpha (rad): the root of (J1) = (J3) in (0, pi/2 - nu)."""
    K = _check("K", K, 0.0, None)
    nu = johanson_nu(delta, phi_w)
    _, s = _geometry(D_roll, S)
    top = min(0.5 * np.pi - nu, np.arccos(0.5 * (1.0 + s)))
    f = lambda th: float(nip_gradient(th, K, D_roll, S) - slip_gradient(th, delta, phi_w, D_roll, S))  # noqa: E731
    grid = np.linspace(0.0, top, 2001)[1:-1]
    vals = nip_gradient(grid, K, D_roll, S) - slip_gradient(grid, delta, phi_w, D_roll, S)
    sign = np.nonzero((vals[:-1] < 0.0) & (vals[1:] >= 0.0))[0]
    if vals[0] >= 0.0:  # extremely stiff powder: the root lies below the first grid point
        return brentq(f, 1e-12 * top, grid[0], xtol=1e-15, rtol=1e-14, maxiter=500)
    if len(sign) == 0:
        raise JohansonInputError(
            f"no nip angle: the nip-region gradient (K = {K}) never reaches the slip gradient below "
            f"pi/2 - nu = {np.degrees(top):.3g} deg (K too small for delta, phi_w)")
    i = int(sign[0])
    return brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-14, maxiter=500)


def nip_pressure(theta, alpha: float, sigma_alpha: float, K: float, D_roll: float, S: float) -> np.ndarray:
    """Pressure in the nip region 0 <= theta <= alpha, Pa (eq. J2)."""
    _, s = _geometry(D_roll, S)
    K = _check("K", K, 0.0, None, lo_open=False)
    th = np.asarray(theta, float)
    g = lambda t: (1.0 + s - np.cos(t)) * np.cos(t)  # noqa: E731
    return sigma_alpha * (g(alpha) / g(th)) ** K


def nip_density(theta, alpha: float, rho_alpha: float, D_roll: float, S: float) -> np.ndarray:
    """Relative density in the nip region from mass conservation without slip (the basis of J2), -:
    rho(theta) = rho_alpha (1 + S/D - cos alpha) cos alpha / ((1 + S/D - cos theta) cos theta)."""
    _, s = _geometry(D_roll, S)
    th = np.asarray(theta, float)
    g = lambda t: (1.0 + s - np.cos(t)) * np.cos(t)  # noqa: E731
    return rho_alpha * g(alpha) / g(th)


def slip_pressure(theta, theta_feed: float, sigma_feed: float, delta: float, phi_w: float, D_roll: float, S: float,
                  n_gauss: int = 64) -> np.ndarray:
    """Pressure in the slip region theta <= theta_feed from the feed pressure at theta_feed, Pa.

    Integrates (J1) along the roll: d sigma/d theta = -(D_roll/2) cos(theta) sigma f_slip(theta), so
    sigma(theta) = sigma_feed exp( int_theta^theta_feed (D_roll/2) cos(t) f_slip(t) dt ) (Gauss-Legendre)."""
    D, _ = _geometry(D_roll, S)
    nu = johanson_nu(delta, phi_w)
    theta_feed = _check("theta_feed", theta_feed, 0.0, 0.5 * np.pi - nu, hi_open=False)
    sigma_feed = _check("sigma_feed", sigma_feed, 0.0, None)
    th = np.asarray(theta, float)
    if np.any((th < 0.0) | (th > theta_feed)):
        raise JohansonInputError("theta must lie in [0, theta_feed]")
    x, w = _gauss(int(n_gauss))
    half = 0.5 * (theta_feed - th)
    t = 0.5 * (theta_feed + th)[..., None] + half[..., None] * x
    integrand = 0.5 * D * np.cos(t) * slip_gradient(t, delta, phi_w, D_roll, S)
    return sigma_feed * np.exp(half * np.sum(w * integrand, axis=-1))


def roll_force_torque(alpha: float, sigma_alpha: float, K: float, D_roll: float, S: float, W: float,
                      n_gauss: int = 96) -> tuple[float, float]:
    """(roll separating force F in N, torque per roll T in N m) from the nip-region pressure (eqs. J5, J6)."""
    D, _ = _geometry(D_roll, S)
    W = _check("W", W, 0.0, None)
    alpha = _check("alpha", alpha, 0.0, 0.5 * np.pi)
    x, w = _gauss(int(n_gauss))
    t = 0.5 * alpha * (x + 1.0)
    sig = nip_pressure(t, alpha, sigma_alpha, K, D_roll, S)
    F = W * 0.5 * D * 0.5 * alpha * float(np.sum(w * sig * np.cos(t)))
    T = W * (0.5 * D) ** 2 * 0.5 * alpha * float(np.sum(w * sig * np.sin(t)))
    return F, T


@dataclass(frozen=True)
class JohansonResult:
    nip_angle: float  # alpha, rad
    sigma_alpha: float  # pressure at the nip angle, Pa
    peak_pressure: float  # sigma_max at theta = 0, Pa (J4)
    roll_force: float  # separating force per roll, N (J5)
    roll_torque: float  # torque per roll, N m (J6)
    theta: np.ndarray  # profile angles (descending, from the feed or nip angle to 0), rad
    pressure: np.ndarray  # pressure profile, Pa
    inputs: dict


def johanson_rolling(K: float, delta: float, phi_w: float, D_roll: float, S: float, W: float, feed_pressure: float,
                     feed_angle: float | None = None, n_profile: int = 201) -> JohansonResult:
    """Johanson's rolling theory for one roll pair.

    ``feed_angle`` None: the feed pressure acts at the nip angle (sigma_alpha = feed_pressure, the usual use of the
    theory with a force-fed screw). Otherwise the slip region (J1) is integrated from ``feed_angle`` (> alpha,
    <= pi/2 - nu) down to alpha with sigma(feed_angle) = feed_pressure."""
    feed_pressure = _check("feed_pressure", feed_pressure, 0.0, None)
    alpha = nip_angle(K, delta, phi_w, D_roll, S)
    th_nip = np.linspace(alpha, 0.0, n_profile)
    if feed_angle is None:
        sigma_alpha = feed_pressure
        th_slip = np.empty(0)
        p_slip = np.empty(0)
    else:
        if not feed_angle > alpha:
            raise JohansonInputError(
                f"feed_angle = {feed_angle!r} rad: must exceed the nip angle {alpha:.6g} rad")
        th_slip = np.linspace(feed_angle, alpha, n_profile)[:-1]
        p_slip = slip_pressure(th_slip, feed_angle, feed_pressure, delta, phi_w, D_roll, S)
        sigma_alpha = float(slip_pressure(alpha, feed_angle, feed_pressure, delta, phi_w, D_roll, S))
    p_nip = nip_pressure(th_nip, alpha, sigma_alpha, K, D_roll, S)
    F, T = roll_force_torque(alpha, sigma_alpha, K, D_roll, S, W)
    result = JohansonResult(alpha, sigma_alpha, float(p_nip[-1]), F, T, np.concatenate([th_slip, th_nip]),
                            np.concatenate([p_slip, p_nip]),
                            dict(K=K, delta=delta, phi_w=phi_w, D_roll=D_roll, S=S, W=W, feed_pressure=feed_pressure,
                                 feed_angle=feed_angle))
    if not (np.all(np.isfinite(result.pressure)) and np.isfinite(F) and np.isfinite(T)):
        raise JohansonInputError(f"non-finite Johanson result for inputs {result.inputs}")
    return result


def wall_friction_angle(mu: float) -> float:
    """phi_w = arctan(mu) (rad) for a Coulomb friction coefficient mu against the roll."""
    return float(np.arctan(_check("mu", mu, 0.0, None, lo_open=False)))


def delta_from_beta(beta, d=0.0, p=None) -> np.ndarray:
    """Effective angle of internal friction delta (rad) from the DPC shear line q = d + p tan(beta).

    Steady (critical) flow on the shear line at the triaxial-compression meridian (sigma_2 = sigma_3) has the Mohr
    circle of radius q/2 centred at p + q/6; Jenike's effective yield locus is the line through the origin tangent to
    it, so sin(delta) = (q/2)/(p + q/6) = 3 M / (6 + M) with M = q/p = tan(beta) + d/p. With d = 0 (or p = None)
    this is the Mohr-Coulomb angle matched to the Drucker-Prager line in triaxial compression. Needs M < 3."""
    M = np.tan(np.asarray(beta, float))
    if p is not None:
        M = M + np.asarray(d, float) / np.asarray(p, float)
    if np.any(~np.isfinite(M) | (M <= 0.0) | (M >= 3.0)):
        raise JohansonInputError(f"q/p = {np.ravel(M)[0]!r}: the shear-line slope must be in (0, 3) for a "
                                 f"Mohr-Coulomb equivalent (beta < 71.57 deg)")
    return np.arcsin(3.0 * M / (6.0 + M))


def K_from_die_curve(rho_lo: float = 0.30, rho_hi: float = 0.80, n: int = 200, params=None) -> float:
    """Compressibility K: least-squares slope of ln(sigma_axial) against ln(rho) on the DPC die curve.

    The die curve (:func:`fem.material.die.die_compaction_curve`, confined uniaxial compaction) is the test Johanson's
    K comes from (sigma ~ rho^K in a uniaxial compaction); the fit is over rho in [rho_lo, rho_hi], equally spaced in
    ln(rho)."""
    lo = _check("rho_lo", rho_lo, 0.0, 1.0)
    hi = _check("rho_hi", rho_hi, lo, 1.0, hi_open=False)
    rho = np.exp(np.linspace(np.log(lo), np.log(hi), int(n)))
    sig = die_compaction_curve(rho, params).axial_stress
    return float(np.polyfit(np.log(rho), np.log(sig), 1)[0])


def johanson_inputs_from_dpc(rho_lo: float = 0.30, rho_hi: float = 0.80, mu_wall: float = 0.4, params=None,
                             delta_at: str = "slip") -> dict:
    """K, delta and phi_w for "the same powder" as the FEM: K from the die curve over [rho_lo, rho_hi]
    (:func:`K_from_die_curve`), phi_w = arctan(mu_wall), delta from the shear-line angle beta (:func:`delta_from_beta`,
    cohesion neglected: d << p tan(beta) in the nip).

    Each input is taken where it acts in Johanson's model. K acts in the nip region, which compacts the powder from
    rho_lo (= rho_alpha) to rho_hi (= rho_gap). delta acts only in the slip region (J1, and nu), where the theory
    keeps the powder at rho_alpha: ``delta_at="slip"`` (default) takes beta(rho_lo); ``delta_at="mean"`` the mean of
    beta(rho) over the K range's ln(rho) grid (it puts the nip region's beta, 66-69 deg for MCC above rho = 0.4,
    into the slip region, whose rho = 0.30 has 54 deg)."""
    if delta_at not in ("slip", "mean"):
        raise JohansonInputError(f"delta_at = {delta_at!r}: allowed 'slip' (beta at rho_lo), 'mean' (mean over "
                                 f"[rho_lo, rho_hi])")
    tables = load_table() if params is None else params
    K = K_from_die_curve(rho_lo, rho_hi, params=tables)
    rho = np.exp(np.linspace(np.log(rho_lo), np.log(rho_hi), 200))
    beta_mean = float(np.mean(dpc_parameters(rho, tables).beta))
    beta = float(np.ravel(dpc_parameters(np.array([rho_lo]), tables).beta)[0]) if delta_at == "slip" else beta_mean
    return {"K": K, "delta": float(delta_from_beta(beta)), "phi_w": wall_friction_angle(mu_wall), "beta": beta,
            "beta_mean": beta_mean, "delta_at": delta_at, "rho_range": (rho_lo, rho_hi), "mu_wall": mu_wall}


def johanson_for_dpc(D_roll: float, S: float, W: float, feed_pressure: float, rho_feed: float = 0.30,
                     mu_wall: float = 0.4, params=None, K_method: str = "lsq", anchor: str = "die",
                     delta_at: str = "slip", n_iter: int = 100, tol: float = 1e-10):
    """Johanson prediction for the DPC powder ("the same powder" as the FEM), self-consistent in density.

    - rho_alpha (density at the nip angle): the die-curve density at the feed pressure, or rho_feed if the feed
      pressure is below the die curve's first point (the powder arrives uncompacted).
    - anchor "die": sigma_alpha = die-curve axial stress at rho_alpha (the powder starts to compact at the nip angle,
      so it is at yield); anchor "feed": sigma_alpha = feed_pressure (classic use of the theory).
    - K is fitted on the die curve over [rho_alpha, rho_gap]; rho_gap = rho_alpha g(alpha)/g(0) (:func:`nip_density`
      at theta = 0) depends on K through the nip angle: fixed point found with Brent's method.
      K_method "lsq": least-squares log-log slope (:func:`K_from_die_curve`);
      "secant": ln(sigma(rho_gap)/sigma(rho_alpha)) / ln(rho_gap/rho_alpha), which makes the power law pass
      through both ends of the die curve.
    - delta from beta(rho_alpha), the slip region's density (``delta_at="slip"``), or the mean over the K range
      (``"mean"``): :func:`johanson_inputs_from_dpc`.
    Returns (JohansonResult, info); info holds K, delta, phi_w, rho_alpha, rho_gap and ``sigma_die_gap``, the die-curve
    axial stress at rho_gap (the peak pressure the DPC itself gives at Johanson's gap density). rho_gap is capped at
    0.99 (``gap_density_clamped``): Johanson's no-slip density ratio then exceeds full density and the prediction is
    outside the theory's range."""
    if K_method not in ("lsq", "secant"):
        raise JohansonInputError(f"K_method = {K_method!r}: allowed 'lsq', 'secant'")
    if anchor not in ("die", "feed"):
        raise JohansonInputError(f"anchor = {anchor!r}: allowed 'die', 'feed'")
    tables = load_table() if params is None else params
    rho_feed = _check("rho_feed", rho_feed, 0.0, 0.99)
    feed_pressure = _check("feed_pressure", feed_pressure, 0.0, None)
    die = lambda r: float(die_compaction_curve(r, tables).axial_stress)  # noqa: E731
    rho_alpha = rho_feed if feed_pressure <= die(rho_feed) else float(
        density_at_axial_stress(feed_pressure, tables, rho_range=(rho_feed, 0.99)))
    sigma_alpha = die(rho_alpha) if anchor == "die" else feed_pressure
    def solve(rho_hi):
        inp = johanson_inputs_from_dpc(rho_alpha, rho_hi, mu_wall, tables, delta_at=delta_at)
        if K_method == "secant":
            inp["K"] = float(np.log(die(rho_hi) / die(rho_alpha)) / np.log(rho_hi / rho_alpha))
        res = johanson_rolling(inp["K"], inp["delta"], inp["phi_w"], D_roll, S, W, sigma_alpha)
        return inp, res, float(nip_density(0.0, res.nip_angle, rho_alpha, D_roll, S))

    # fixed point rho_gap(rho_hi) = rho_hi, solved with Brent's method on [1.001 rho_alpha, 0.99]
    lo, hi = 1.001 * rho_alpha, 0.99
    if solve(hi)[2] >= hi:
        inp, res, _ = solve(hi)
        rho_gap = hi
    else:
        g = lambda r: solve(r)[2] - r  # noqa: E731
        if g(lo) <= 0.0:
            raise JohansonInputError(f"johanson_for_dpc: no density increase through the nip (rho_alpha = {rho_alpha})")
        rho_gap = brentq(g, lo, hi, xtol=tol, rtol=1e-12, maxiter=int(n_iter))
        inp, res, _ = solve(rho_gap)
    info = dict(inp, K_method=K_method, anchor=anchor, rho_alpha=rho_alpha, rho_gap=rho_gap, sigma_alpha=sigma_alpha,
                sigma_die_gap=die(rho_gap), gap_density_clamped=bool(rho_gap >= 0.99))
    return res, info
