"""Verification cases of the DPC material (fem.dpc) and the die reference (part of `rollcomp verify fem`).

Every case returns the dict of the verification interface: name, quantity, unit, expected, measured, rel_error,
tolerance, passed, parameters. ``expected`` comes from the raw table rows (interpolated here by hand, not by
:mod:`fem.dpc.parameters`) or from an identity of the theory (0 for residuals and jumps; there ``rel_error`` is the
measured value itself, already made dimensionless as stated in ``parameters["normalisation"]``).
"""

from __future__ import annotations

import math

import numpy as np

from fem.dpc import (ALPHA, RHO0, cap_surface_Fc, dpc_parameters, flow_direction, flow_surface_residual, load_table,
                     rate_invariants, shear_surface_Fs, stress_from_rate, stress_invariants, transition_surface_Ft,
                     yield_function)
from fem.johanson import johanson_nu, nip_angle, nip_gradient, nip_pressure
from fem.material.die import die_compaction_curve
from fem.material.die_elastoplastic import die_compaction_elastoplastic
from pipeline.verification import Case, Catalogue

__all__ = ["run_cases", "CATALOGUE"]

EXTRA_DENSITIES = (0.35, 0.52, 0.88, 0.98)   # the full set's yield cases beside rho = 0.65

CATALOGUE = Catalogue(__name__, [
    Case("dpc_hydrostatic_yield", "hydrostatic_yield_pressure", 1e-10, "Pb(ln(rho/rho0)) from the raw table rows "
         "(eq. 3.4 on the p axis), rho = 0.65"),
    Case("dpc_shear_yield", "shear_yield_q", 1e-10, "shear line q = d + p0 tan(beta) (eq. 3.1), raw table rows, "
         "rho = 0.65"),
    *[Case(f"dpc_hydrostatic_yield_rd{r:.2f}", "hydrostatic_yield_pressure", 1e-10, f"as dpc_hydrostatic_yield, "
           f"rho = {r:.2f}", quick=False) for r in EXTRA_DENSITIES],
    *[Case(f"dpc_shear_yield_rd{r:.2f}", "shear_yield_q", 1e-10, f"as dpc_shear_yield, rho = {r:.2f}", quick=False)
      for r in EXTRA_DENSITIES],
    Case("dpc_cap_transition_continuity", "max_junction_gap", 1e-10, "identity: cap (3.4), transition (3.5) and "
         "shear line (3.1) meet (0)"),
    Case("dpc_cap_transition_normal_continuity", "max_junction_normal_angle", 1e-6, "identity: equal normals at the "
         "junctions (0 rad)"),
    Case("flow_stress_surface_residual", "max_relative_residual", 1e-8, "identity: stress_from_rate on the flow "
         "surface (0)"),
    Case("flow_stress_cap_residual", "max_relative_residual", 1e-8, "identity: on the DPC cap (eq. 3.4) when "
         "compacting (0)"),
    Case("flow_stress_associativity", "max_sin_angle_normal_rate", 1e-8, "identity: normal parallel to "
         "(-eps_v, eps_q), associated flow (0)"),
    Case("flow_stress_continuity", "max_relative_jump", 1e-6, "identity: continuous across eps_v = 0 and towards "
         "the apex (0)"),
    Case("die_reference_self_consistency", "axial_stress", 1e-10, "die reference (bisection on eq. 3.4, normality "
         "ratio 2/3) against stress_from_rate"),
    Case("die_elastoplastic_rigid_limit", "axial_stress", 1e-4, "rigid-plastic die reference, approached as 1/scale "
         "by the elasto-plastic return (E x 1e5)"),
    Case("johanson_nip_gradient_identity", "nip_pressure_gradient_over_pressure", 1e-7, "Johanson eq. J3 against "
         "the numerical derivative of the profile J2"),
    Case("johanson_incompressible_limit", "K_times_nip_angle", 1e-3, "closed-form K -> infinity limit of J1 = J3"),
])


def _case(name, quantity, unit, expected, measured, tolerance, parameters, rel_error=None):
    return CATALOGUE.record(name, quantity, unit, expected, measured, tolerance, parameters, rel_error)


def _bracket(x, xs):
    i = int(np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2))
    return i, i + 1


def _yield_along(path, lo, hi):
    """First point of a monotone loading path s -> path(s) where the composite yield function reaches 0 (bisection)."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if path(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def case_dpc_hydrostatic_yield(rho: float = 0.65, name: str = "dpc_hydrostatic_yield") -> dict:
    """Hydrostatic stress path sigma = -p I from p = 0: yields where the cap meets the p axis, at Pb(ln(rho/rho0))."""
    T = load_table()
    eps = math.log(rho / RHO0)
    i, j = _bracket(eps, T.eps_pl)
    e_i, e_j, P_i, P_j = (float(T.eps_pl[i]), float(T.eps_pl[j]), float(T.Pb[i]) / 1e6, float(T.Pb[j]) / 1e6)
    expected = (P_i + (eps - e_i) / (e_j - e_i) * (P_j - P_i)) * 1e6
    par = dpc_parameters(rho, T)
    measured = _yield_along(lambda p: float(yield_function(p, 0.0, par)), 0.0, 10.0 * float(par.Pb) + 1e6)
    return _case(name, "hydrostatic_yield_pressure", "Pa", expected, measured, 1e-10,
                 {"rho": rho, "rho0": RHO0, "eps_v_pl": eps, "alpha": ALPHA,
                  "hardening_rows": {"eps_v_pl": [e_i, e_j], "Pb_MPa": [P_i, P_j]},
                  "path": "sigma = -p I, p increasing from 0; first p with F(p, 0) >= 0"})


def case_dpc_shear_yield(rho: float = 0.65, p0: float = 4.0e6, name: str = "dpc_shear_yield") -> dict:
    """Deviatoric path at constant p0 (below the transition): yields on the shear line q = d + p0 tan(beta)."""
    T = load_table()
    i, j = _bracket(rho, T.rho_dpc)
    r_i, r_j = float(T.rho_dpc[i]), float(T.rho_dpc[j])
    w = (rho - r_i) / (r_j - r_i)
    d_rows = [float(T.d[i]) / 1e6, float(T.d[j]) / 1e6]
    b_rows = [math.degrees(float(T.beta[i])), math.degrees(float(T.beta[j]))]
    d = (d_rows[0] + w * (d_rows[1] - d_rows[0])) * 1e6
    beta = math.radians(b_rows[0] + w * (b_rows[1] - b_rows[0]))
    expected = d + p0 * math.tan(beta)
    par = dpc_parameters(rho, T)
    if not p0 < float(par.Pa) * (1 - ALPHA * math.tan(beta)):
        raise ValueError(f"p0 = {p0} Pa is not in the shear region at rho = {rho}")
    measured = _yield_along(lambda q: float(yield_function(p0, q, par)), 0.0, 10.0 * expected)
    return _case(name, "shear_yield_q", "Pa", expected, measured, 1e-10,
                 {"rho": rho, "p": p0, "alpha": ALPHA,
                  "dpc_rows": {"rho": [r_i, r_j], "d_MPa": d_rows, "beta_deg": b_rows},
                  "path": "p = p0 fixed, q increasing from 0; first q with F(p0, q) >= 0"})


def _grad(F, p, q, h):
    return np.array([(F(p + h, q) - F(p - h, q)) / (2 * h), (F(p, q + h) - F(p, q - h)) / (2 * h)])


def _angle(a, b):
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    return abs(math.atan2(a[0] * b[1] - a[1] * b[0], float(a @ b)))


def case_dpc_cap_transition_continuity(rhos=(0.3, 0.45, 0.65, 0.85, 0.97)) -> list[dict]:
    """Cap (3.4), transition (3.5) and shear line (3.1) meet with equal value and normal at their junctions.

    Junction cap/transition: the cap top (Pa, B) found from Fc alone (q on Fc = 0 at p = Pa). Junction transition/
    shear: the point of the transition circle nearest the shear line, found by minimising |Fs| on Ft = 0 numerically.
    Measured: max |F_other| / X at the junctions, and the max angle between the two surfaces' gradients there
    (central differences, h = 1e-6 X)."""
    T = load_table()
    gap, ang = 0.0, 0.0
    for rho in rhos:
        par = dpc_parameters(rho, T)
        X = float(par.X)
        beta, Pa = float(par.beta), float(par.Pa)
        c = 1 + ALPHA - ALPHA / math.cos(beta)
        Fc = lambda p, q: float(cap_surface_Fc(p, q, par))  # noqa: E731
        Ft = lambda p, q: float(transition_surface_Ft(p, q, par))  # noqa: E731
        Fs = lambda p, q: float(shear_surface_Fs(p, q, par))  # noqa: E731
        q_top = c * X  # Fc(Pa, q) = 0  <=>  R q / c = R X
        gap = max(gap, abs(Fc(Pa, q_top)) / X, abs(Ft(Pa, q_top)) / X)
        ang = max(ang, _angle(_grad(Fc, Pa, q_top, 1e-6 * X), _grad(Ft, Pa, q_top, 1e-6 * X)))
        # transition circle: centre (Pa, qc), radius r; scan the angle for the point closest to the shear line
        qc, r = (1 - ALPHA / math.cos(beta)) * X, ALPHA * X
        t = np.linspace(math.pi / 2, math.pi, 20001)
        k = int(np.argmax(shear_surface_Fs(Pa + r * np.cos(t), qc + r * np.sin(t), par)))
        lo, hi = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
        for _ in range(100):  # golden-free ternary refinement of max Fs on the circle
            m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
            f1 = Fs(Pa + r * math.cos(m1), qc + r * math.sin(m1))
            f2 = Fs(Pa + r * math.cos(m2), qc + r * math.sin(m2))
            lo, hi = (m1, hi) if f1 < f2 else (lo, m2)
        tt = 0.5 * (lo + hi)
        pt, qt = Pa + r * math.cos(tt), qc + r * math.sin(tt)
        gap = max(gap, abs(Fs(pt, qt)) / X, abs(Ft(pt, qt)) / X)
        ang = max(ang, _angle(_grad(Ft, pt, qt, 1e-6 * X), _grad(Fs, pt, qt, 1e-6 * X)))
    params = {"rho": list(rhos), "alpha": ALPHA, "normalisation": "X = d + Pa tan(beta)"}
    return [_case("dpc_cap_transition_continuity", "max_junction_gap", "1", 0.0, gap, 1e-10, params, rel_error=gap),
            _case("dpc_cap_transition_normal_continuity", "max_junction_normal_angle", "rad", 0.0, ang, 1e-6,
                  dict(params, normalisation="angle in rad"), rel_error=ang)]


def _random_rates(n: int, seed: int):
    rng = np.random.default_rng(seed)
    D = rng.normal(size=(n, 3, 3))
    D = 0.5 * (D + np.swapaxes(D, 1, 2))
    # mix in pure compaction, pure dilation and nearly isochoric rates
    D[: n // 4] -= 3.0 * np.eye(3)
    D[n // 4: n // 2] += 3.0 * np.eye(3)
    tr = np.trace(D[n // 2: 3 * n // 4], axis1=1, axis2=2)
    D[n // 2: 3 * n // 4] -= (tr / 3 * (1 - 1e-3))[:, None, None] * np.eye(3)
    rho = rng.uniform(0.3, 0.99, size=n)
    return D, rho


def case_flow_stress_surface(n: int = 4000, seed: int = 7) -> list[dict]:
    """Stresses of stress_from_rate (eps0 = 0): on the flow surface, on the DPC cap (eq. 3.4) when compacting, and with
    the surface normal parallel to (-eps_v, eps_q) (associated flow)."""
    T = load_table()
    D, rho = _random_rates(n, seed)
    sig = stress_from_rate(D, rho, T, eps0=0.0)
    p, q = stress_invariants(sig)
    par = dpc_parameters(rho, T)
    res = float(np.max(np.abs(flow_surface_residual(p, q, par))))
    eps_v, eps_q, _ = rate_invariants(D)
    comp = eps_v < 0
    par_c = dpc_parameters(rho[comp], T)
    cap_res = float(np.max(np.abs(cap_surface_Fc(p[comp], q[comp], par_c)) / (par_c.R * par_c.X)))
    n_p, n_q = flow_direction(p, q, par)
    m = np.hypot(eps_v, eps_q)
    sin_angle = float(np.max(np.abs(n_p * eps_q / m - n_q * (-eps_v) / m)))
    dot = float(np.min(n_p * (-eps_v) / m + n_q * eps_q / m))
    params = {"n_rates": n, "seed": seed, "rho_range": [0.3, 0.99], "alpha": ALPHA, "eps0": 0.0,
              "n_compacting": int(comp.sum())}
    return [
        _case("flow_stress_surface_residual", "max_relative_residual", "1", 0.0, res, 1e-8,
              dict(params, normalisation="sqrt(((p-Pa)/A)^2+(q/B)^2)-1"), rel_error=res),
        _case("flow_stress_cap_residual", "max_relative_residual", "1", 0.0, cap_res, 1e-8,
              dict(params, normalisation="Fc (eq. 3.4) / (R X), compacting rates only"), rel_error=cap_res),
        _case("flow_stress_associativity", "max_sin_angle_normal_rate", "1", 0.0, sin_angle, 1e-8,
              dict(params, normalisation="|n x (-eps_v, eps_q)|/|(-eps_v, eps_q)|", min_cos=dot),
              rel_error=sin_angle if dot > 0 else float("inf")),
    ]


def case_flow_stress_continuity(rhos=(0.3, 0.6, 0.9), h: float = 1e-9) -> dict:
    """The stress map is continuous across the compaction/dilation junction (eps_v = 0) and towards the apex.

    Rates D(phi) = -cos(phi)/3 I + sin(phi) E_dev (E_dev: unit-eps_q deviator), phi in [0, pi]: measured is the
    largest |sigma(phi + h) - sigma(phi - h)| / B at phi = pi/2 and at phi = pi - h."""
    T = load_table()
    E = np.diag([-1.0, -1.0, 2.0]) / 2.0  # deviatoric, e:e = 3/2 -> eps_q = 1

    def D(phi):  # eps_v = -cos(phi), eps_q = sin(phi)
        return -math.cos(phi) / 3.0 * np.eye(3) + math.sin(phi) * E

    jump = 0.0
    for rho in rhos:
        par = dpc_parameters(rho, T)
        B = float((1 + ALPHA - ALPHA / np.cos(par.beta)) * par.X)
        for phi0 in (math.pi / 2, math.pi - 2 * h):
            s1 = stress_from_rate(D(phi0 - h), rho, T)
            s2 = stress_from_rate(D(phi0 + h), rho, T)
            jump = max(jump, float(np.max(np.abs(s2 - s1))) / B)
    return _case("flow_stress_continuity", "max_relative_jump", "1", 0.0, jump, 1e-6,
                 {"rho": list(rhos), "h_rad": h, "alpha": ALPHA, "normalisation": "max |d sigma| / B"},
                 rel_error=jump)


def case_die_reference_self_consistency(rhos=None) -> dict:
    """Die reference (bisection on eq. 3.4 with normality ratio 2/3) against stress_from_rate(diag(0, 0, -1), rho)."""
    rhos = np.linspace(0.3, 0.99, 70) if rhos is None else np.asarray(rhos, float)
    T = load_table()
    curve = die_compaction_curve(rhos, T)
    sig = stress_from_rate(np.broadcast_to(np.diag([0.0, 0.0, -1.0]), (len(rhos), 3, 3)), rhos, T)
    err = np.abs(-sig[:, 2, 2] - curve.axial_stress) / curve.axial_stress
    err_lat = np.abs(-sig[:, 0, 0] - curve.lateral_stress) / curve.axial_stress
    k = int(np.argmax(err))
    return _case("die_reference_self_consistency", "axial_stress", "Pa", curve.axial_stress[k], -sig[k, 2, 2],
                 1e-10, {"rho": [float(rhos[0]), float(rhos[-1]), len(rhos)], "alpha": ALPHA,
                         "worst_rho": float(rhos[k]), "max_lateral_rel_error": float(np.max(err_lat)),
                         "path": "D = diag(0, 0, -1): confined uniaxial compaction"},
                 rel_error=max(float(np.max(err)), float(np.max(err_lat))))


def case_die_elastoplastic_rigid_limit(scale: float = 1e5, n_steps: int = 100) -> dict:
    """Abaqus-style elasto-plastic integration of the die path (implicit cap return, E scaled by ``scale``) from the
    rigid-plastic state at rho = 0.35 to 0.9: approaches the rigid-plastic die reference as 1/scale."""
    c = die_compaction_elastoplastic(0.9, n_steps, elastic_scale=scale, n_out=20, start_rho=0.35)
    ref = die_compaction_curve(c.rho).axial_stress
    err = np.abs(c.axial_stress / ref - 1.0)
    k = int(np.argmax(err))
    return _case("die_elastoplastic_rigid_limit", "axial_stress", "Pa", ref[k], c.axial_stress[k], 1e-4,
                 {"rho_range": [0.35, 0.9], "elastic_scale": scale, "n_steps": n_steps, "alpha": ALPHA,
                  "worst_rho": float(c.rho[k]), "expected_error_order": "1/elastic_scale"},
                 rel_error=float(err[k]))


_JOHANSON = {"D_roll": 0.10, "S": 0.002, "K": 4.0, "delta_deg": 50.0, "phi_w_deg": math.degrees(math.atan(0.4))}


def case_johanson_nip_gradient() -> dict:
    """Johanson nip-region profile (J2) differentiated numerically reproduces the gradient equation (J3)."""
    P = _JOHANSON
    D, S, K = P["D_roll"], P["S"], P["K"]
    alpha = nip_angle(K, math.radians(P["delta_deg"]), math.radians(P["phi_w_deg"]), D, S)
    th = np.linspace(0.05, 0.95, 19) * alpha
    h = 1e-6
    dsig = (nip_pressure(th + h, alpha, 1.0, K, D, S) - nip_pressure(th - h, alpha, 1.0, K, D, S)) / (2 * h)
    measured = -dsig / (0.5 * D * np.cos(th)) / nip_pressure(th, alpha, 1.0, K, D, S)
    expected = nip_gradient(th, K, D, S)
    err = np.abs(measured / expected - 1.0)
    k = int(np.argmax(err))
    return _case("johanson_nip_gradient_identity", "nip_pressure_gradient_over_pressure", "1/m", expected[k],
                 measured[k], 1e-7, dict(P, h_rad=h, theta_over_alpha=[0.05, 0.95, 19]), rel_error=float(err[k]))


def case_johanson_incompressible_limit(K: float = 1e5) -> dict:
    """K -> infinity: K alpha -> 4 (pi/2 - nu) tan(delta) / ((1 - S/D)(cot(A0 - mu) - cot(A0 + mu))), A0 = (nu+pi/2)/2
    (small-angle expansion of the gradient balance (J1) = (J3))."""
    P = _JOHANSON
    D, S = P["D_roll"], P["S"]
    delta, phi_w = math.radians(P["delta_deg"]), math.radians(P["phi_w_deg"])
    nu = johanson_nu(delta, phi_w)
    mu, A0 = math.pi / 4 - delta / 2, (nu + math.pi / 2) / 2
    cot = lambda z: 1.0 / math.tan(z)  # noqa: E731
    expected = 4 * (math.pi / 2 - nu) * math.tan(delta) / ((1 - S / D) * (cot(A0 - mu) - cot(A0 + mu)))
    measured = K * nip_angle(K, delta, phi_w, D, S)
    return _case("johanson_incompressible_limit", "K_times_nip_angle", "rad", expected, measured, 1e-3,
                 dict(P, K=K))


def run_cases(quick: bool = False) -> list[dict]:
    """All material cases; ``quick`` drops the extra densities (the whole set runs in well under a second)."""
    cases = [case_dpc_hydrostatic_yield(), case_dpc_shear_yield()]
    if not quick:
        cases += [case_dpc_hydrostatic_yield(r, f"dpc_hydrostatic_yield_rd{r:.2f}") for r in EXTRA_DENSITIES]
        cases += [case_dpc_shear_yield(r, 0.3 * float(dpc_parameters(r).Pa), f"dpc_shear_yield_rd{r:.2f}")
                  for r in EXTRA_DENSITIES]
    cases += case_dpc_cap_transition_continuity()
    cases += case_flow_stress_surface(1000 if quick else 20000)
    cases.append(case_flow_stress_continuity())
    cases.append(case_die_reference_self_consistency())
    cases.append(case_die_elastoplastic_rigid_limit())
    cases += [case_johanson_nip_gradient(), case_johanson_incompressible_limit()]
    return cases
