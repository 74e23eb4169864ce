"""Elasto-plastic (Abaqus-style) integration of the DPC model along the confined uniaxial (die) compaction path.

A second, independent route to the die curve, and the size of the rigid-plastic assumption of the flow formulation.
Model (Abaqus "Drucker-Prager/Cap" with density-dependent parameters through a user field variable):

- hypoelastic, isotropic: dp = K_b(rho) dv_e, dq = 3 G(rho) dgamma_e, K_b = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu)),
  E(rho), nu(rho) from the elastic table at the current (total) relative density rho;
- yield: shear line (eq. 3.1), transition (eq. 3.5), cap (eq. 3.4) with d, beta, R at the current rho and
  Pa = (Pb - R d)/(1 + R tan beta), Pb(eps_v_pl) from the hardening table (eps_v_pl: plastic volumetric compaction);
- flow: associated on the cap; on the shear line and the transition the Abaqus potential
  G_s = sqrt(((p - Pa) tan beta)^2 + (q / (1 + alpha - alpha/cos beta))^2) (non-associated);
- kinematics (compression positive): axial log strain e, lateral strain 0, so dv = de, dgamma = (2/3) de, and
  rho = rho0 exp(e).

Integration: elastic predictor; if the trial state is outside, the elastic part of the step is found by bisection and
the rest is returned by backward Euler (unknowns p, q, eps_v_pl, d lambda; Newton with a finite-difference Jacobian,
parameters at the end-of-step density). First order in the step, stable for stiff elasticity.
Compression positive; Pa.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import NamedTuple

import numpy as np

from fem.dpc import CAP, SHEAR, TRANSITION, DPCTable, MaterialInputError, load_table
from fem.material.die import die_compaction_curve

__all__ = ["DieCurveEP", "die_compaction_elastoplastic"]


class DieCurveEP(NamedTuple):
    axial_strain: np.ndarray  # compressive axial log strain e, -
    rho: np.ndarray  # total (loaded) relative density rho0 exp(e)
    rho_plastic: np.ndarray  # rho0 exp(eps_v_pl): the density the hardening table sees
    axial_stress: np.ndarray  # Pa
    lateral_stress: np.ndarray  # Pa
    p: np.ndarray  # Pa
    q: np.ndarray  # Pa
    region: np.ndarray  # -1 elastic step, else fem.dpc SHEAR / TRANSITION / CAP


def _interp(x: float, xs: list, ys: list) -> tuple[float, float]:
    """Clamped piecewise-linear interpolation and its slope (0 outside)."""
    if x <= xs[0]:
        return ys[0], 0.0
    if x >= xs[-1]:
        return ys[-1], 0.0
    i = bisect_right(xs, x) - 1
    s = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
    return ys[i] + s * (x - xs[i]), s


def _surface(reg, p, q, d, beta, R, Pa, a):
    """(F, dF/dp, dF/dq, dF/dPa) of the active surface (eqs. 3.1, 3.4, 3.5)."""
    tb = math.tan(beta)
    X = d + Pa * tb
    if reg == CAP:
        c = 1.0 + a - a / math.cos(beta)
        k = (R / c) ** 2
        S = math.hypot(p - Pa, R * q / c)
        return S - R * X, (p - Pa) / S, k * q / S, -(p - Pa) / S - R * tb
    if reg == TRANSITION:
        w = 1.0 - a / math.cos(beta)
        qc = w * X
        S = math.hypot(p - Pa, q - qc)
        if q > qc:
            return S - a * X, (p - Pa) / S, (q - qc) / S, (-(p - Pa) - (q - qc) * w * tb) / S - a * tb
        sgn = 1.0 if p >= Pa else -1.0  # continuous extension below the centre (as fem.dpc.yield_function)
        return abs(p - Pa) - a * X + (q - qc), sgn, 1.0, -sgn - a * tb - w * tb
    return q - d - p * tb, -tb, 1.0, 0.0


def _flow_dir(reg, p, q, d, beta, R, Pa, a):
    """Flow direction m = dG/d(p, q): the cap gradient (associated) or the Abaqus shear potential G_s (unit)."""
    f, n_p, n_q, f_Pa = _surface(reg, p, q, d, beta, R, Pa, a)
    if reg == CAP:
        return f, n_p, n_q, f_Pa, n_p, n_q
    c = 1.0 + a - a / math.cos(beta)
    m_p, m_q = (p - Pa) * math.tan(beta) ** 2, q / c**2
    mm = math.hypot(m_p, m_q)
    return f, n_p, n_q, f_Pa, m_p / mm, m_q / mm


def die_compaction_elastoplastic(rho_max: float = 0.9, n_steps: int = 20000, table: DPCTable | None = None,
                                 elastic_scale: float = 1.0, n_out: int = 400,
                                 start_rho: float | None = None) -> DieCurveEP:
    """Integrate the die path from the stress-free state at rho0 up to the total density ``rho_max``.

    ``start_rho``: start instead on the rigid-plastic die state at that density (eps_v_pl = ln(start_rho/rho0), the
    stress of :func:`fem.material.die.die_compaction_curve`): skips the initial shear-line phase, so that a large
    ``elastic_scale`` tests the rigid-plastic limit.

    ``table``: default the packaged tables (alpha = 0.01). ``elastic_scale`` multiplies E (a large value approaches
    the rigid-plastic limit of :mod:`fem.material.die`); ``n_steps`` equal increments of log strain; about ``n_out``
    states are returned."""
    T = load_table() if table is None else table
    a = T.alpha
    if not (np.isfinite(rho_max) and T.rho0 < rho_max < 1.0):
        raise MaterialInputError(f"rho_max = {rho_max!r}: must be in ({T.rho0}, 1)")
    if not (np.isfinite(elastic_scale) and elastic_scale > 0):
        raise MaterialInputError(f"elastic_scale = {elastic_scale!r}: must be finite and > 0")
    n_steps = int(n_steps)
    if n_steps < 100:
        raise MaterialInputError(f"n_steps = {n_steps}: use at least 100")
    L = lambda arr: [float(v) for v in arr]  # noqa: E731
    r_dpc, d_t, b_t, R_t = L(T.rho_dpc), L(T.d), L(T.beta), L(T.R)
    e_t, Pb_t = L(T.eps_pl), L(T.Pb)
    r_el, E_t, nu_t = L(T.rho_el), L(T.E), L(T.nu)

    def geo(rho):  # d, beta, R at rho
        return _interp(rho, r_dpc, d_t)[0], _interp(rho, r_dpc, b_t)[0], _interp(rho, r_dpc, R_t)[0]

    def state(rho, vp):  # d, beta, R, Pa, dPa/dvp
        d, beta, R = geo(rho)
        Pb, dPb = _interp(vp, e_t, Pb_t)
        den = 1.0 + R * math.tan(beta)
        return d, beta, R, (Pb - R * d) / den, dPb / den

    def region_of(p, d, beta, Pa):
        X = d + Pa * math.tan(beta)
        if p >= Pa:
            return CAP
        return TRANSITION if p >= Pa - a * X * math.sin(beta) else SHEAR

    def F_any(p, q, rho, vp):  # composite value (for the elastic check)
        d, beta, R, Pa, _ = state(rho, vp)
        return _surface(region_of(p, d, beta, Pa), p, q, d, beta, R, Pa, a)[0]

    e_max = math.log(rho_max / T.rho0)
    de = e_max / n_steps
    out_every = max(n_steps // max(int(n_out), 1), 1)
    p = q = vp = e = 0.0
    if start_rho is not None:
        if not (T.rho0 <= start_rho < rho_max):
            raise MaterialInputError(f"start_rho = {start_rho!r}: must be in [{T.rho0}, rho_max)")
        c0 = die_compaction_curve(start_rho, T)
        p, q, vp = float(c0.p), float(c0.q), math.log(start_rho / T.rho0)
        e = vp
        de = (e_max - e) / n_steps
    rows = [(e, T.rho0 * math.exp(e), T.rho0 * math.exp(vp), p + 2 * q / 3, p - q / 3, p, q, -1)]
    for step in range(1, n_steps + 1):
        rho_old = T.rho0 * math.exp(e)
        e += de
        rho = T.rho0 * math.exp(e)
        E = _interp(rho, r_el, E_t)[0] * elastic_scale
        nu = _interp(rho, r_el, nu_t)[0]
        Kb, G3 = E / (3.0 * (1.0 - 2.0 * nu)), 3.0 * E / (2.0 * (1.0 + nu))
        dv, dg = de, 2.0 * de / 3.0
        p_tr, q_tr = p + Kb * dv, q + G3 * dg
        reg = -1
        if F_any(p_tr, q_tr, rho, vp) > 0.0:
            f_old = F_any(p, q, rho_old, vp)
            if f_old < 0.0:  # elastic part of the step first: F along the elastic path is monotone; bisection
                lo, hi = 0.0, 1.0
                for _ in range(40):
                    r = 0.5 * (lo + hi)
                    rho_r = rho_old * math.exp(r * de)
                    if F_any(p + r * Kb * dv, q + r * G3 * dg, rho_r, vp) > 0.0:
                        hi = r
                    else:
                        lo = r
                r = lo
                p, q = p + r * Kb * dv, q + r * G3 * dg
                rho_old = rho_old * math.exp(r * de)
                dv, dg = (1.0 - r) * dv, (1.0 - r) * dg
                p_tr, q_tr = p + Kb * dv, q + G3 * dg
            d, beta, R, Pa, dPa = state(rho_old, vp)
            reg = region_of(p, d, beta, Pa)
        if reg != -1 and reg != CAP:  # shear / transition: forward Euler with the continuum tangent
            f0, n_p, n_q, f_Pa, m_p, m_q = _flow_dir(reg, p, q, d, beta, R, Pa, a)
            hr = 1e-7
            d1, b1, R1 = geo(rho_old + hr)
            d2, b2, R2 = geo(rho_old - hr)
            Pb0 = _interp(vp, e_t, Pb_t)[0]
            Pa1 = (Pb0 - R1 * d1) / (1 + R1 * math.tan(b1))
            Pa2 = (Pb0 - R2 * d2) / (1 + R2 * math.tan(b2))
            F_rho = (_surface(reg, p, q, d1, b1, R1, Pa1, a)[0] - _surface(reg, p, q, d2, b2, R2, Pa2, a)[0]) / (2 * hr)
            denom = n_p * Kb * m_p + n_q * G3 * m_q - f_Pa * dPa * m_p
            if not denom > 0.0:
                raise MaterialInputError(f"die_compaction_elastoplastic: loss of uniqueness at rho = {rho:.4f} "
                                         f"(region {reg})")
            dlam = max((n_p * Kb * dv + n_q * G3 * dg + F_rho * (rho - rho_old)) / denom, 0.0)
            p, q = p_tr - Kb * dlam * m_p, q_tr - G3 * dlam * m_q
            vp += dlam * m_p
            for _ in range(2):  # drift correction onto F = 0 at the new state
                d, beta, R, Pa, _ = state(rho, vp)
                reg = region_of(p, d, beta, Pa)
                f, g_p, g_q, _ = _surface(reg, p, q, d, beta, R, Pa, a)
                t = f / (g_p * g_p + g_q * g_q)
                p, q = p - t * g_p, q - t * g_q
        elif reg == CAP:
            # backward-Euler return: unknowns (p, q, vp, dlam) with
            #   p = p_tr - Kb dlam m_p,  q = q_tr - 3G dlam m_q,  vp = vp_n + dlam m_p,  F(p, q; rho, vp) = 0
            vp_n = vp
            scale = max(abs(p_tr), abs(q_tr), 1.0)

            def resid(x):
                p_, q_, vp_, dl = x
                d, beta, R, Pa, _ = state(rho, vp_)
                reg_ = CAP
                f, _, _, _, m_p, m_q = _flow_dir(CAP, p_, q_, d, beta, R, Pa, a)
                return np.array([(p_ - p_tr + Kb * dl * m_p) / scale, (q_ - q_tr + G3 * dl * m_q) / scale,
                                 vp_ - vp_n - dl * m_p, f / scale]), reg_

            x = np.array([p, q, vp, 0.0])
            hs = np.array([1e-8 * scale, 1e-8 * scale, 1e-10, 1e-10])
            for _it in range(60):
                r0, reg = resid(x)
                if np.max(np.abs(r0)) < 1e-13:
                    break
                J = np.empty((4, 4))
                for j in range(4):
                    xh = x.copy()
                    xh[j] += hs[j]
                    J[:, j] = (resid(xh)[0] - r0) / hs[j]
                try:
                    dx = np.linalg.solve(J, -r0)
                except np.linalg.LinAlgError:
                    raise MaterialInputError(f"die_compaction_elastoplastic: singular return at rho = {rho:.4f}")
                n0, lam = float(np.max(np.abs(r0))), 1.0
                for _ls in range(30):  # backtracking: the tables' kinks make the residual only piecewise smooth
                    xt = x + lam * dx
                    xt[1] = max(xt[1], 0.0)
                    if float(np.max(np.abs(resid(xt)[0]))) < n0:
                        break
                    lam *= 0.5
                x = xt
            else:
                raise MaterialInputError(f"die_compaction_elastoplastic: return mapping did not converge at "
                                         f"rho = {rho:.4f} (residual {np.max(np.abs(r0)):.2e}); use more steps")
            p, q, vp = float(x[0]), float(x[1]), float(x[2])
            d, beta, R, Pa, _ = state(rho, vp)
            if region_of(p, d, beta, Pa) != CAP:
                raise MaterialInputError(f"die_compaction_elastoplastic: cap return left the cap at rho = {rho:.4f}")
        else:
            p, q = p_tr, q_tr
        if not (math.isfinite(p) and math.isfinite(q) and math.isfinite(vp)):
            raise MaterialInputError(f"die_compaction_elastoplastic: non-finite state at step {step}")
        if step % out_every == 0 or step == n_steps:
            rows.append((e, rho, T.rho0 * math.exp(vp), p + 2.0 * q / 3.0, p - q / 3.0, p, q, reg))
    cols = list(zip(*rows))
    return DieCurveEP(*(np.asarray(c, dtype=np.int8 if i == 7 else float) for i, c in enumerate(cols)))
