"""Verification cases of the FEM flow (docs/fem-flow.md); the material cases live in fem/verify_material.py.

Each case returns the dict of the verification interface.  ``quick=True`` runs the CI variants: a short nip domain
(the last 2 cm before the gap, roll angle ≤ 23.5°) on a coarse hex mesh; the full variants use the whole domain
from the inlet plane z1 and finer meshes.  Every case runs the scenes' model (the scene schema's defaults,
fem/flow/settings.py) but for the values it sets, each with its reason.
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx (see fem/stage.py)
import numpy as np

from fem.dpc import dpc_parameters, load_table, stress_ufl
from fem.feeds import periodic_inlet, uniform_inlet
from fem.flow import FlowSettings
from fem.flow.outputs import kinematic_nip_angle, nip_angle_from_slip
from fem.flow.time_scheme import oscillation_amplification
from fem.johanson import johanson_for_dpc, johanson_nu, johanson_rolling
from fem.material.die import die_compaction_curve
from fem.nip_run import run_settings
from fem.scene_settings import RATE0_REL_MIN, FEMSettings, default_speed
from meshes.nip_mesh import NipGeometry, NipMeshParams
from pipeline.scene import load_scene
from pipeline.verification import Case, Catalogue

__all__ = ["run_cases", "CATALOGUE", "case_mass_balance_steady", "case_uniform_inlet_width_symmetry",
           "case_mesh_convergence_peak_pressure", "case_die_compaction_density_curve",
           "case_johanson_peak_pressure_ratio", "case_inlet_period_in_nip",
           "case_mass_balance_periodic", "case_mass_balance_tiny_nip", "case_inlet_signal_survival"]

_CACHE: dict = {}
ROOT = Path(__file__).resolve().parents[1]

_MASS = "inlet mass rate over the same window (discrete budget; storage and clipped mass also <= 1 % of the inflow)"
CATALOGUE = Catalogue(__name__, [
    Case("die_compaction_density_curve", "axial_stress", 0.01, "direct die integration of the DPC "
         "(fem.material.die) along the density curve"),
    Case("mass_balance_steady", "outlet_mass_rate", 0.01, "inlet mass rate, uniform inlet, steady state"),
    Case("uniform_inlet_width_symmetry", "max_relative_spread_over_width", 0.01, "uniform over the width (0; "
         "uniform inlet, frictionless seals)"),
    Case("johanson_peak_pressure_ratio", "peak_pressure_fem_over_johanson", 1.0, "Johanson (1965) peak pressure, "
         "same powder and throughput; rel_error max(r, 1/r) - 1 (factor 2 either way)"),
    Case("johanson_nip_angle", "nip_angle", 0.25, "Johanson (1965) nip angle alpha (docs/johanson.md)"),
    Case("mesh_convergence_peak_pressure", "peak_pressure_finest", 0.05, "Richardson extrapolation over 3 meshes "
         "(observed order in range)"),
    *[Case("inlet_period_in_nip", f"period_of_{t}", 0.05, "the screw period T_S of the periodic inlet "
           "(sine fit)") for t in ("density_A", "density_B", "pressure_A", "pressure_B")],
    Case("mass_balance_periodic", "outlet_mass_rate_period_mean", 0.01, _MASS + ", periodic inlet"),
    Case("mass_balance_tiny_nip", "outlet_mass_rate_last_period", 0.01, _MASS + ", the tiny nip cut at 45 deg"),
    Case("inlet_signal_survival", "gap_density_amplitude", 0.10, "first harmonic of the gap density of a periodic "
         "inlet, the scene's time scheme and step (quick: b050h_quick, full: b050h_standard) against the same at "
         "half (quick) or a quarter (full) of the step"),
])


_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


def _base(quick: bool, **flow_kw):
    if quick:
        geo = NipGeometry(z_in=0.19)
        mesh = NipMeshParams(n_z=6, n_y=2, n_x=3)
    else:
        geo = NipGeometry(z_in=0.18)
        mesh = NipMeshParams(n_z=12, n_y=3, n_x=6)
    flow = FlowSettings(**flow_kw)      # the scenes' model (schema defaults) but for what a case sets, and why
    return FEMSettings(geometry=geo, mesh=mesh, flow=flow, n_x_out=9 if quick else 21, n_angle_out=13)


def _uniform_run(quick: bool):
    """Uniform inlet, frictionless seals, marched to a steady state (shared by two cases)."""
    key = ("uniform", quick)
    if key not in _CACHE:
        st = _base(quick, seal_friction=0.0)      # frictionless seals: the solution is uniform over the width
        st = replace(st, t_end=3.25 if quick else 8.0, record_from=0.0)
        U = default_speed(st)
        m = run_settings(st, uniform_inlet(U))
        _CACHE[key] = (st, U, m)
    return _CACHE[key]


def case_mass_balance_steady(quick: bool = False) -> dict:
    """Inlet mass rate ∫ρ u·n over the inlet equals the outlet rate in the (periodic) steady state, last period."""
    st, U, m = _uniform_run(quick)
    s = m["_series"]
    n = max(2, int(round(st.period / st.flow.dt)))
    qi, qo = float(np.mean(s["mass_in"][-n:])), float(np.mean(s["mass_out"][-n:]))
    return _case("mass_balance_steady", "outlet_mass_rate", "m^3/s (relative density x volume rate)", qi, qo, 0.01,
                 {"inlet_speed_m_s": U, "rho_in": st.flow.inlet_density, "t_end_s": st.t_end, "window_s": n * st.flow.dt,
                  "inlet_area_m2": float(st.geometry.area(st.geometry.z_in)), "quick": quick,
                  "expected_is": "rho_in * U * inlet area (the prescribed inflow)"})


def case_uniform_inlet_width_symmetry(quick: bool = False) -> dict:
    """Uniform inlet, frictionless seals: ribbon density and peak roll pressure uniform over the width (max dev.)."""
    st, U, m = _uniform_run(quick)
    s = m["_series"]
    rho = s["density_gap"][-1]
    pk = np.max(0.5 * (s["pressure_upper"][-1] + s["pressure_lower"][-1]), axis=0)
    dev = max(float((rho.max() - rho.min()) / rho.mean()), float((pk.max() - pk.min()) / pk.mean()))
    return _case("uniform_inlet_width_symmetry", "max_relative_spread_over_width", "1", 0.0, dev, 0.01,
                 {"mu_seal": 0.0, "inlet_speed_m_s": U, "rho_gap_min_max": [float(rho.min()), float(rho.max())],
                  "peak_pressure_min_max_Pa": [float(pk.min()), float(pk.max())], "quick": quick}, rel_error=dev)


def _johanson_run(quick: bool, mesh: tuple[int, int] | None = None):
    """Johanson (1965) for the FEM's powder and rolls, and the uniform-inlet FEM fed at Johanson's throughput.

    Like with like: Johanson's no-slip nip carries ρ_α h(α) cos α ω_R R per unit width, i.e. a ribbon density
    ρ_gap,J = ρ_in g(α)/g(0) (``fem.johanson.nip_density``, ρ_α = ρ_in = 0.30: the powder arrives uncompacted);
    the FEM's throughput is prescribed by its inlet (ρ_in U A_in), so the FEM is fed with
    U = ρ_gap,J g w_R ω_R R / (ρ_in A_in).  At the default throughput (ribbon density 0.6) mass conservation alone
    forbids a no-slip zone above ~11.7° (ρ_in h(θ) cos θ = 0.6 g), whatever the material: no comparison of nip angles
    is meaningful there.  ``mesh``: (n_z, n_y) instead of the case's 24 × 8 (quick) or 36 × 8 (full), for the mesh
    study (benchmarks/fem_johanson_mesh.py)."""
    key = ("johanson", quick, mesh)
    if key not in _CACHE:
        # a small friction smoothing: the FEM nip angle grows with v_0 (docs/fem-flow.md); one element layer across
        # the width: uniform inlet and frictionless seals make the solution x-independent
        st = _base(quick, seal_friction=0.0, friction_smoothing_rel=0.02)
        # the time step of the mesh study (TIME_CONVERGED_STEPS): the time error below the mesh error
        n_z, n_y = mesh or ((24, 8) if quick else (36, 8))
        st = replace(st, mesh=replace(st.mesh, n_z=n_z, n_y=n_y, n_x=1), n_x_out=3, n_angle_out=49,
                     flow=replace(st.flow, dt=st.period / TIME_CONVERGED_STEPS))
        g, fl = st.geometry, st.flow
        # feed pressure below the die curve's first point: ρ_α = ρ_in and σ_α = σ_die(ρ_in) (anchor "die")
        res, info = johanson_for_dpc(g.d_roll, g.gap, g.w_roll, feed_pressure=1.0, rho_feed=fl.inlet_density,
                                     mu_wall=fl.roll_friction)
        U = info["rho_gap"] * g.gap * g.w_roll * fl.omega_roll * g.radius / (fl.inlet_density * float(g.area(g.z_in)))
        st = replace(st, t_end=3.25 if quick else 8.0, record_from=0.0, uniform_inlet_velocity=U)
        m = run_settings(st, uniform_inlet(U))
        _CACHE[key] = (st, U, res, info, m)
    return _CACHE[key]


def _johanson_alpha(st, **kw) -> float:
    """Johanson's α for the case's powder and rolls with other input choices (``johanson_for_dpc`` keywords), for
    the record: ``K_method="secant"`` (K from the die curve's secant over [ρ_in, ρ_gap]) or ``delta_at="mean"``
    (δ from the mean β over the nip region's densities); docs/johanson.md."""
    g, fl = st.geometry, st.flow
    res, _ = johanson_for_dpc(g.d_roll, g.gap, g.w_roll, feed_pressure=1.0, rho_feed=fl.inlet_density, mu_wall=fl.roll_friction,
                              **kw)
    return float(res.nip_angle)


def johanson_feed(theta, pressure, delta: float, phi_w: float) -> tuple[float, float]:
    """Where and at what pressure Johanson's slip region (J1) is fed from a FEM profile ``pressure(theta)``
    (theta ascending, rad; Pa): at the FEM's most upstream angle, or at Johanson's top angle π/2 − ν if the FEM
    domain reaches higher: the slip gradient is positive only below π/2 − ν."""
    th = np.asarray(theta, float)
    th_feed = min(float(th[-1]), 0.5 * np.pi - johanson_nu(delta, phi_w) - 1e-9)
    return th_feed, float(np.interp(th_feed, th, np.asarray(pressure, float)))


def case_johanson_peak_pressure_ratio(quick: bool = False, mesh: tuple[int, int] | None = None) -> list[dict]:
    """Peak pressure and nip angle of the uniform-inlet FEM against Johanson (1965), same powder, rolls, μ and
    throughput (:func:`_johanson_run`).

    FEM nip angle: the upstream end of the quasi-stick zone that reaches the gap — scanning upstream from the gap,
    the first roll angle where the slip (u − v_roll)·t on the roll, averaged over the last period (centre line,
    both rolls), falls below −5 % of the roll speed (the per-step crossing jumps between steps on a flat slip
    profile, so the profile is averaged first).  Also recorded: the angle at slip fractions of 2 and 10 % (the
    regularised friction has no sharp stick point: the slip grows smoothly from the gap, so the angle depends on
    the fraction), and Johanson's α moved to the FEM's density at α by Johanson's own kinematics
    ρ_α h(α) cos α = ρ_gap S (``fem.flow.outputs.kinematic_nip_angle`` with ρ = the FEM's ρ(α)): Johanson keeps
    ρ = ρ_in up to α, the DPC compacts the slip region, and, the throughput being prescribed, a denser slip region
    starts sticking nearer the gap.  Johanson: the angle where
    the slip- and nip-region pressure gradients are equal (the powder stops slipping there).  Tolerance of the nip
    angle 25 %: Muliadi, Litster & Wassgren, Powder Technol. 221 (2012) 90-100, found 2-D FEM and Johanson nip
    angles to agree within 25 % for typical pharmaceutical powders.

    Peak pressure: Johanson's own prediction for this powder, σ_α = σ_die(ρ_α) at ρ_α = ρ_in (``johanson_for_dpc``
    with anchor "die"): his nip region starts where the powder, still at ρ_α, begins to compact, i.e. where it
    stands on its compaction curve, and σ = σ_α (ρ/ρ_α)^K is a fit of that curve only if (ρ_α, σ_α) lies on it.
    Reported with a factor-2 tolerance either way (rel_error = max(r, 1/r) − 1 ≤ 1): Johanson's gap pressures are generally
    larger than the FEM's (same source), and σ_max/σ_α = (ρ_gap/ρ_α)^K is exponential in K (docs/johanson.md).
    Also recorded: Johanson's whole model fed at the FEM's inlet pressure and angle (slip region J1 down to α, then
    J2), the nip region J2 fed at the FEM's own pressure at Johanson's α, and the FEM's pressure and density at α."""
    st, U, res, info, m = _johanson_run(quick, mesh)
    s = m["_series"]
    g = st.geometry
    n = max(1, int(round(st.period / st.flow.dt)))
    th = np.asarray(s["roll_angle"])
    p_mean = np.mean(0.5 * (s["pressure_upper"][-n:] + s["pressure_lower"][-n:]), axis=0)     # (na, nx)
    p_c = p_mean[:, p_mean.shape[1] // 2]
    pk = float(np.mean(np.max(p_mean, axis=0)))
    v_roll = st.flow.omega_roll * g.radius
    slip_mean = np.mean(s["slip_centre"][-n:], axis=0)
    nip, neutral = nip_angle_from_slip(th, slip_mean, v_roll)
    rho_gap_fem = float(np.mean(s["density_gap"][-n:]))
    rho_c = np.mean(s["density_mid"][-n:], axis=0)
    rho_c = rho_c[:, rho_c.shape[1] // 2]
    # Johanson's kinematics (ρ_in h(α) cos α = ρ_gap,J S) with the FEM's density at α in place of ρ_in
    rho_at_alpha = float(np.interp(res.nip_angle, th, rho_c))
    alpha_moved = kinematic_nip_angle(th, np.full_like(th, rho_at_alpha), info["rho_gap"], g.gap, g.d_roll)
    nip_steps = np.asarray(s["nip_angle"][-n:])
    th_feed, feed = johanson_feed(th, p_c, info["delta"], info["phi_w"])
    slip_j = johanson_rolling(info["K"], info["delta"], info["phi_w"], g.d_roll, g.gap, g.w_roll, feed,
                              feed_angle=th_feed)
    p_fem_alpha = float(np.interp(res.nip_angle, th, p_c))
    # J2 from the FEM's own pressure at Johanson's α to the gap: σ_max = p_FEM(α) (g(α)/g(0))^K
    peak_from_fem_alpha = float(p_fem_alpha * res.peak_pressure / res.sigma_alpha)
    par = {"K": info["K"], "delta_rad": info["delta"], "phi_w_rad": info["phi_w"], "rho_in": st.flow.inlet_density,
           "johanson_rho_gap": info["rho_gap"], "fem_rho_gap": rho_gap_fem,
           "inlet_speed_m_s": U, "D_roll": g.d_roll, "S": g.gap, "W": g.w_roll, "mu_roll": st.flow.roll_friction,
           "fem_domain_max_angle_rad": float(th[-1]), "fem_inlet_pressure_Pa": float(p_c[-1]),
           "johanson_feed_angle_rad": th_feed, "johanson_feed_pressure_Pa": feed,
           "fem_neutral_angle_rad": neutral,
           "fem_nip_angle_per_step_mean_min_max_rad": [float(nip_steps.mean()), float(nip_steps.min()),
                                                       float(nip_steps.max())],
           "fem_slip_over_roll_speed_at_deg": {f"{d:g}": float(np.interp(np.radians(d), th, slip_mean) / v_roll)
                                               for d in (0, 3, 6, 10, 14, 17.3, 20, 23)},
           "fem_pressure_at_johanson_alpha_Pa": p_fem_alpha,
           "johanson_slip_pressure_at_alpha_from_fem_inlet_Pa": float(slip_j.sigma_alpha),
           "fem_density_at_johanson_alpha": rho_at_alpha,
           "fem_mass_balance_rel_error": m["mass_balance_rel_error"], "quick": quick,
           "johanson_nip_angle_secant_K_rad": _johanson_alpha(st, K_method="secant"),
           "johanson_nip_angle_mean_delta_rad": _johanson_alpha(st, delta_at="mean"),
           "johanson_delta_at": info["delta_at"], "johanson_beta_rad": info["beta"],
           "fem_nip_angle_at_slip_fraction_rad": {f"{f:g}": nip_angle_from_slip(th, slip_mean, v_roll, f)[0]
                                                  for f in (0.02, 0.05, 0.10)},
           "johanson_alpha_at_fem_density_at_alpha_rad": alpha_moved,
           "fem_density_at_johanson_alpha_over_rho_in": rho_at_alpha / st.flow.inlet_density,
           "fem_mesh_nz_ny": [st.mesh.n_z, st.mesh.n_y],
           "fem_profiles_centre_line": {"roll_angle_rad": th.tolist(),
                                        "slip_over_roll_speed": (slip_mean / v_roll).tolist(),
                                        "density": rho_c.tolist(), "pressure_Pa": p_c.tolist()},
           "fem_nip_definition": "upstream end of the zone adjacent to the gap where the slip (x = 0, mean of both "
                                 "rolls, mean over the last period) is >= -5 % of the roll speed"}
    ratio = pk / res.peak_pressure
    # a factor 2 either way: max(r, 1/r) − 1 ≤ 1 (|r − 1| ≤ 1 let any ratio below 2 pass, 0.18 included)
    factor_err = max(ratio, 1.0 / ratio) - 1.0 if ratio > 0 else float("inf")
    return [_case("johanson_peak_pressure_ratio", "peak_pressure_fem_over_johanson", "1", 1.0, ratio, 1.0,
                  dict(par, fem_peak_Pa=pk, johanson_peak_Pa=res.peak_pressure,
                       johanson_sigma_alpha_Pa=res.sigma_alpha,
                       johanson_anchor="sigma_alpha = die-curve axial stress at rho_alpha = rho_in (johanson_for_dpc, "
                                       "anchor 'die')",
                       johanson_fed_at_fem_inlet_peak_Pa=slip_j.peak_pressure,
                       peak_ratio_fed_at_fem_inlet=pk / slip_j.peak_pressure,
                       johanson_fed_at_fem_inlet="slip region from the FEM's pressure at its most upstream roll angle, "
                                                 "or at Johanson's top angle pi/2 - nu if the domain reaches higher",
                       johanson_nip_region_from_fem_pressure_at_alpha_peak_Pa=peak_from_fem_alpha,
                       peak_ratio_nip_region_from_fem_pressure_at_alpha=pk / peak_from_fem_alpha,
                       rel_error_definition="max(r, 1/r) - 1 (a factor-2 tolerance either way)"),
                  rel_error=factor_err),
            _case("johanson_nip_angle", "nip_angle", "rad", res.nip_angle, nip, 0.25, par)]


def _sine_fit(t, y, T0):
    """Least-squares y ≈ a + b t + c sin(2πt/T) + d cos(2πt/T); best T by a bounded scalar search around T0."""
    from scipy.optimize import minimize_scalar

    def res(T):
        A = np.column_stack([np.ones_like(t), t - t.mean(), np.sin(2 * np.pi * t / T), np.cos(2 * np.pi * t / T)])
        c, r, *_ = np.linalg.lstsq(A, y, rcond=None)
        return float(np.sum((A @ c - y) ** 2)), c

    Ts = np.linspace(0.5 * T0, 2.0 * T0, 61)
    best = Ts[int(np.argmin([res(T)[0] for T in Ts]))]
    o = minimize_scalar(lambda T: res(T)[0], bounds=(max(0.5 * T0, best - 0.05 * T0), min(2 * T0, best + 0.05 * T0)),
                        method="bounded", options={"xatol": 1e-6 * T0})
    T = float(o.x)
    c = res(T)[1]
    return T, float(np.hypot(c[2], c[3])), float(np.arctan2(c[3], c[2]))


def case_inlet_period_in_nip(quick: bool = False) -> list[dict]:
    """Periodic inlet u_z = U (1 + a sin(2πt/T_S − πx/w)): ribbon density and pressure at A and B oscillate with T_S.

    Fit over at least two periods after the transient; reports amplitude and the inlet-to-gap phase lag."""
    st, U, amp, m = _periodic_run(quick)
    s = m["_series"]
    t = s["times"]
    T = st.period
    out = []
    w = st.geometry.w_roll
    for trace in ("density_A", "density_B", "pressure_A", "pressure_B"):
        Tf, a, ph = _sine_fit(t, s[trace], T)
        xs = -0.5 * w + 0.005 if trace.endswith("A") else 0.5 * w - 0.005
        ph_in = -np.pi * xs / w                         # inlet phase at that x (sin argument offset)
        lag = float(((ph_in - ph) % (2 * np.pi)) / (2 * np.pi) * T)
        mean = float(np.mean(s[trace]))
        out.append(_case("inlet_period_in_nip", f"period_of_{trace}", "s", T, Tf, 0.05,
                         {"trace": trace, "amplitude": a, "relative_amplitude": a / mean if mean else float("nan"),
                          "phase_lag_s": lag, "inlet_amplitude": amp, "inlet_speed_m_s": U,
                          "fit_window_s": [float(t[0]), float(t[-1])], "quick": quick}))
    return out


def _periodic_run(quick: bool):
    """Periodic inlet u_z = U (1 + a sin(2πt/T_S − πx/w)), seals with μ = 0.4, marched past the transient and
    recorded over two screw periods (shared by the period and the periodic mass-balance cases).

    The full domain runs at T_S/48: at T_S/24 its Newton cuts steps and the stored mass does not settle."""
    key = ("periodic", quick)
    if key not in _CACHE:
        st = _base(quick)
        T = st.period
        if not quick:
            st = replace(st, flow=replace(st.flow, dt=T / 48))
        t_tr = 2.5 if quick else 4.0
        st = replace(st, t_end=t_tr + 2.0 * T + 1e-9, record_from=t_tr)
        U = default_speed(st)
        amp = 0.2
        m = run_settings(st, periodic_inlet(U, amp, T, st.geometry.w_roll))
        _CACHE[key] = (st, U, amp, m)
    return _CACHE[key]


def case_mass_balance_periodic(quick: bool = False) -> dict:
    """Mass balance in the periodic steady state: with the periodic inlet of :func:`case_inlet_period_in_nip`, the
    outlet mass rate ∫_out ρ u·n averaged over the last screw period equals the inlet rate ∫_in ρ_in |u·n| over the
    same period within 1 %.  In a periodic state the stored mass ∫ρ dx returns to its value after one period, so
    the period means must agree; the case also requires the storage rate and the mass removed by the density clip
    (the only sink of the discrete scheme, fem/flow/solver.py) to stay below 1 % of the inflow, so that the
    agreement is not a cancellation of a still-filling nip against a clip."""
    st, U, amp, m = _periodic_run(quick)
    # the last period's budget as the stage writes it to metrics.json (fem/stage.py; its closure in − out = storage
    # + clipped is tested in tests/fem/test_flow_tiny_nip.py): the storage is taken from the state before the
    # window's first step, so that it covers the same steps as the mean rates
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    storage, clipped = m["mass_storage_rate_last_period"], m["mass_clipped_rate_last_period"]
    c = _case("mass_balance_periodic", "outlet_mass_rate_period_mean", "m^3/s (relative density x volume rate)",
              qi, qo, 0.01,
              {"inlet_speed_m_s": U, "inlet_amplitude": amp, "rho_in": st.flow.inlet_density, "mu_seal": st.flow.seal_friction,
               "window_s": [m["t_end_s"] - st.period, m["t_end_s"]], "storage_rate_over_inflow": storage / qi,
               "clipped_rate_over_inflow": clipped / qi,
               "budget_residual_over_inflow": (qi - qo - storage - clipped) / qi, "step_cuts": m["step_cuts"],
               "ribbon_density_estimate": m["ribbon_density_estimate"], "ribbon_density_mean": m["ribbon_density_mean"],
               "quick": quick, "expected_is": "mean inlet mass rate over the last screw period"})
    c["passed"] = bool(c["passed"] and abs(storage) <= 0.01 * qi and abs(clipped) <= 0.01 * qi)
    return c


def case_mass_balance_tiny_nip(quick: bool = False) -> dict:
    """The tiny scene's nip (rolls d = 6 cm, w = 3 cm, gap 4.5 mm, 40 rpm; T_S = 0.3125 s; Q1, μ = 0.4 on rolls, seals
    and walls) cut at 45° roll angle, uniform feed at the mass-balance ribbon density 0.65: in steady state the
    outlet mass rate over the last period equals the inflow within 1 %, with storage and clipped mass below 1 %.
    The full tiny domain (inlet at 75°) jams at the density ceiling instead; this case shows that the scheme
    conserves mass on this geometry where the nip can pass the feed."""
    R, z_gap = 0.03, 0.074
    geo = NipGeometry(d_roll=2 * R, w_roll=0.03, gap=0.0045, w_chamber=0.05,
                      z_in=z_gap - R * math.sin(math.radians(45.0)), z_gap=z_gap)
    T = 0.3125
    omega = 40.0 * 2 * math.pi / 60
    # the regularisation the scene adaptor raises the tiny scene's to (RATE0_REL_MIN of the process rate)
    flow = FlowSettings(omega_roll=omega, dt=T / 24, strain_rate_reg=RATE0_REL_MIN * omega * R / geo.gap)
    st = FEMSettings(geometry=geo, mesh=NipMeshParams(n_z=8, n_y=3, n_x=8 if quick else 16), flow=flow, period=T,
                     t_end=(3 if quick else 6) * T, ribbon_density_target=0.65, fields_every=0, n_x_out=5,
                     n_angle_out=9)
    U = default_speed(st)
    m = run_settings(st, uniform_inlet(U))
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    c = _case("mass_balance_tiny_nip", "outlet_mass_rate_last_period", "m^3/s (relative density x volume rate)",
              qi, qo, 0.01,
              {"roll_angle_inlet_deg": 45.0, "inlet_speed_m_s": U, "t_end_s": st.t_end,
               "storage_rate_over_inflow": m["mass_storage_rate_last_period"] / qi,
               "clipped_rate_over_inflow": m["mass_clipped_rate_last_period"] / qi,
               "ribbon_density_estimate": m["ribbon_density_estimate"],
               "ribbon_density_mean": m["ribbon_density_mean"], "quick": quick})
    c["passed"] = bool(c["passed"] and abs(m["mass_storage_rate_last_period"]) <= 0.01 * qi
                       and abs(m["mass_clipped_rate_last_period"]) <= 0.01 * qi)
    return c


def _peak_last_period(st, s) -> float:
    """Peak over the roll angle of the mean of both rolls' pressure on the centre line, mean over the last period."""
    n = max(1, int(round(st.period / st.flow.dt)))
    p = 0.5 * (s["pressure_upper"][-n:] + s["pressure_lower"][-n:])        # (n, na, nx)
    j = p.shape[2] // 2
    return float(np.mean(np.max(p[:, :, j], axis=1)))


def _profile_last_period(st, s) -> dict:
    """Centre-line pressure profile (mean of both rolls, mean over the last period) and what the convergence case
    reports of it: the peak, its roll angle, the pressure at the minimum gap (θ = 0, on the outlet row) and the
    roll separating force per unit width F_y / w_R (mean of both rolls)."""
    n = max(1, int(round(st.period / st.flow.dt)))
    p = 0.5 * (s["pressure_upper"][-n:] + s["pressure_lower"][-n:])
    pm = np.mean(p[:, :, p.shape[2] // 2], axis=0)
    th = np.asarray(s["roll_angle"])
    fy = 0.5 * (np.abs(s["force_upper"][-n:, 1]) + np.abs(s["force_lower"][-n:, 1]))
    return {"peak": _peak_last_period(st, s), "peak_angle_deg": float(np.degrees(th[int(np.argmax(pm))])),
            "p_gap": float(pm[0]), "force_per_width": float(np.mean(fy)) / st.geometry.w_roll}


def _richardson(v, h_ratio: float) -> tuple[float, float]:
    """Observed order p = log_r(|v1 − v2| / |v2 − v3|) and P∞ = v3 + (v3 − v2)/(r^p − 1) (nan if not monotone)."""
    v1, v2, v3 = v
    d1, d2 = v2 - v1, v3 - v2
    if d2 == 0 or d1 == 0 or np.sign(d1) != np.sign(d2):
        return float("nan"), float("nan")
    order = math.log(abs(d1) / abs(d2)) / math.log(h_ratio)
    return order, (v3 + d2 / (h_ratio ** order - 1) if order > 0 else float("nan"))


#: observed orders accepted as consistent with the scheme: the roll pressure is a stress, one derivative of the Q1
#: velocity, so its formal pointwise order is 1 (at most 2 where it superconverges); an order far outside this
#: range on three meshes means they are not in the asymptotic range
ORDER_RANGE = (0.5, 2.5)

#: time steps per screw period of the cases that need the time error below the mesh error (mesh convergence,
#: Johanson)
TIME_CONVERGED_STEPS = 96


def case_mesh_convergence_peak_pressure(quick: bool = False) -> dict:
    """Peak roll pressure of the marched (density-transported) steady state on 3 meshes refined by 2 in the profile.

    Uniform inlet, frictionless seals, so the solution does not vary over the width and one element layer in x is
    enough.  Each mesh is marched to t_end and the peak is averaged over the last period, at T_S/96
    (``TIME_CONVERGED_STEPS``): a mesh study needs the time error below the mesh error.  The pressure is sampled
    every 0.1° of roll angle: the peak sits one to two elements upstream of the outlet row.
    Richardson on the finest three meshes: observed order p = log2(|P1 − P2| / |P2 − P3|),
    P∞ = P3 + (P3 − P2)/(2^p − 1).  Passed when the differences shrink, the observed order lies in ORDER_RANGE
    (consistent with the scheme) and the finest value is within 5 % of P∞.  The roll force per unit width, its
    order and the peak angle are reported alongside.  The full case runs a fourth mesh (profile ×8) and gates the
    finest three (its coarsest mesh is not in the asymptotic range); the coarsest triplet's order is reported too."""
    st = _base(quick, seal_friction=0.0)      # frictionless seals: one element layer across the width suffices
    st = replace(st, flow=replace(st.flow, dt=st.period / TIME_CONVERGED_STEPS))
    na = 241 if quick else 481
    st = replace(st, t_end=3.25 if quick else 5.0, record_from=0.0, n_x_out=3, n_angle_out=na)
    U = default_speed(st)
    refs = (1.0, 2.0, 4.0) if quick else (1.0, 2.0, 4.0, 8.0)
    rows, dofs, mass = [], [], []
    for r in refs:
        mp = replace(st.mesh, n_z=round(st.mesh.n_z * r), n_y=round(st.mesh.n_y * r), n_x=1)
        m = run_settings(replace(st, mesh=mp), uniform_inlet(U))
        rows.append(_profile_last_period(st, m["_series"]))
        dofs.append(m["n_velocity_dofs"])
        mass.append(m["mass_balance_rel_error"])
    peaks = [r["peak"] for r in rows]
    forces = [r["force_per_width"] for r in rows]
    h_ratio = refs[1] / refs[0]
    order, p_inf = _richardson(peaks[-3:], h_ratio)
    order_f, f_inf = _richardson(forces[-3:], h_ratio)
    order_coarse = _richardson(peaks[:3], h_ratio)[0] if len(refs) > 3 else order
    p3 = peaks[-1]
    ok = np.isfinite(order) and ORDER_RANGE[0] <= order <= ORDER_RANGE[1]
    rel = abs(p3 - p_inf) / abs(p_inf) if np.isfinite(p_inf) else float("inf")
    c = _case("mesh_convergence_peak_pressure", "peak_pressure_finest", "Pa", p_inf if np.isfinite(p_inf) else p3,
              p3, 0.05,
              {"refinements": list(refs), "mesh_profiles": [[round(st.mesh.n_z * r), round(st.mesh.n_y * r)]
                                                            for r in refs],
               "peaks_Pa": peaks, "velocity_dofs": dofs, "observed_order": order,
               "observed_order_coarsest_three": order_coarse,
               "order_range_accepted": list(ORDER_RANGE), "peak_angle_deg": [r["peak_angle_deg"] for r in rows],
               "pressure_at_gap_Pa": [r["p_gap"] for r in rows], "force_per_width_N_m": forces,
               "force_observed_order": order_f, "force_richardson_N_m": f_inf, "n_angle_samples": na,
               "mass_balance_rel_error": mass, "t_end_s": st.t_end, "dt_s": st.flow.dt,
               "velocity_degree": st.flow.velocity_degree,
               "quick": quick,
               "what": "marched steady state (density transported), mean over the last period"},
              rel_error=rel)
    c["passed"] = bool(c["passed"] and ok)
    return c


def case_die_compaction_density_curve(quick: bool = False, qdeg: int = 4) -> dict:
    """Single column of elements in confined uniaxial compaction (FE solve of the flow stress, density advanced by
    mass conservation from the FE rate) against the direct die integration of fem.material.die.

    Q2 hexahedra (``fem.velocity_degree: 2``) need quadrature degree 4 (3×3×3 Gauss points): with 2×2×2 points this
    column converges to a spurious hourglass state with alternating compaction and dilation (``qdeg=2`` shows it)."""
    import dolfinx_solver  # noqa: F401
    import basix.ufl
    import dolfinx
    import dolfinx.fem.petsc
    import ufl
    from mpi4py import MPI
    from petsc4py import PETSc

    comm = MPI.COMM_WORLD
    H0, a = 0.01, 0.002
    n = 4 if quick else 10
    mesh = dolfinx.mesh.create_box(comm, [[0, 0, 0], [a, a, H0]], [1, 1, n], dolfinx.mesh.CellType.hexahedron)
    V = dolfinx.fem.functionspace(mesh, basix.ufl.element("Lagrange", mesh.basix_cell(), 2, shape=(3,)))
    table = load_table()
    c = {k: dolfinx.fem.Constant(mesh, 0.0) for k in ("Pa", "A", "A_t", "B")}
    rate = 1.0                                    # 1/s axial compaction rate
    eps0 = 1e-6 * rate
    r0 = dolfinx.fem.Constant(mesh, eps0)
    cv = dolfinx.fem.Constant(mesh, 0.0)
    u, v = dolfinx.fem.Function(V), ufl.TestFunction(V)
    sig = stress_ufl(ufl.sym(ufl.grad(u)), c["Pa"], c["A"], c["A_t"], c["B"], r0, cv)
    F = ufl.inner(sig, ufl.sym(ufl.grad(v))) * ufl.dx(metadata={"quadrature_degree": qdeg})
    fdim = 2
    bcs = []
    for i, loc in ((0, lambda x: np.isclose(x[0], 0) | np.isclose(x[0], a)),
                   (1, lambda x: np.isclose(x[1], 0) | np.isclose(x[1], a)),
                   (2, lambda x: np.isclose(x[2], 0))):
        f = dolfinx.mesh.locate_entities_boundary(mesh, fdim, loc)
        bcs.append(dolfinx.fem.dirichletbc(0.0, dolfinx.fem.locate_dofs_topological(V.sub(i), fdim, f), V.sub(i)))
    ftop = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda x: np.isclose(x[2], H0))
    bcs.append(dolfinx.fem.dirichletbc(-rate * H0, dolfinx.fem.locate_dofs_topological(V.sub(2), fdim, ftop),
                                       V.sub(2)))
    prob = dolfinx.fem.petsc.NonlinearProblem(
        F, u, bcs=bcs, petsc_options_prefix="die_column_",
        petsc_options={"snes_type": "newtonls", "snes_rtol": 1e-10, "snes_atol": 1e-9, "snes_stol": 0.0,
                       "snes_max_it": 50, "ksp_type": "preonly",
                       "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})
    ev_form = dolfinx.fem.form(ufl.tr(ufl.sym(ufl.grad(u))) * ufl.dx)
    szz_form = dolfinx.fem.form(-sig[2, 2] * ufl.dx)
    vol = a * a * H0
    rho, rho_end = 0.30, (0.6 if quick else 0.85)
    n_steps = 8 if quick else 30
    dlnr = math.log(rho_end / rho) / n_steps
    rhos, sz = [], []
    u.interpolate(lambda x: np.vstack([0 * x[0], 0 * x[0], -0.5 * rate * x[2]]))   # start away from the solution
    for k in range(n_steps):
        rho_mid = rho * math.exp(0.5 * dlnr)
        p = dpc_parameters(np.array([rho_mid]), table)
        for kk in c:
            c[kk].value = float(getattr(p, kk)[0])
        prob.solve()
        if prob.solver.getConvergedReason() <= 0:
            raise RuntimeError("die column: Newton did not converge")
        ev = comm.allreduce(dolfinx.fem.assemble_scalar(ev_form)) / vol      # = −rate (homogeneous)
        dt = dlnr / (-ev)                                                    # dρ/ρ = −ε̇_v dt
        rho = rho * math.exp(-ev * dt)
        rhos.append(rho_mid)
        sz.append(comm.allreduce(dolfinx.fem.assemble_scalar(szz_form)) / vol)
    rhos, sz = np.array(rhos), np.array(sz)
    ref = die_compaction_curve(rhos).axial_stress
    err = np.abs(sz / ref - 1.0)
    k = int(np.argmax(err))
    return _case("die_compaction_density_curve", "axial_stress", "Pa", ref[k], sz[k], 0.01,
                 {"rho_range": [float(rhos[0]), float(rhos[-1])], "n_elements": n, "eps0_over_rate": eps0 / rate,
                  "final_rho": rho, "final_rho_expected": rho_end, "max_rel_error": float(err.max()),
                  "quick": quick})


#: the signal-survival reference's step refinement over the scene's step (quick, full)
SIGNAL_REFERENCE_REFINEMENT = (2, 4)
#: the scenes whose FEM time scheme the signal case tests (quick, full)
SIGNAL_SCENES = ("b050h_quick", "b050h_standard")


def _uniform_sine_inlet(speed: float, amplitude: float, period: float):
    """Inlet u_z = speed (1 + amplitude sin(2π t/T_S)), uniform over the section (the width-uniform screw signal)."""
    def f(points, t):
        p = np.asarray(points, float)
        out = np.zeros((len(p), 3))
        out[:, 2] = speed * (1.0 + amplitude * math.sin(2 * math.pi * t / period))
        return out
    return f


def _harmonic(t, y, period):
    """Amplitude and phase of the first harmonic at the known period: least squares y ≈ a + b t + c sin + d cos."""
    t = np.asarray(t, float)
    A = np.column_stack([np.ones_like(t), t - t.mean(), np.sin(2 * np.pi * t / period),
                         np.cos(2 * np.pi * t / period)])
    c, *_ = np.linalg.lstsq(A, np.asarray(y, float), rcond=None)
    return float(np.hypot(c[2], c[3])), float(np.arctan2(c[3], c[2])), float(c[0])


def _signal_run(quick: bool, scheme: str, steps: int, extrapolate: bool = False) -> dict:
    """The periodic-inlet run of :func:`case_inlet_signal_survival` with one time scheme and step; cached.

    The quick domain (the last 2 cm, 6 × 2 × 3), and for the full variant the same domain on a mesh refined by 2 in
    the profile: the full verification domain (from z1) does not settle in 8 periods with this inlet."""
    import time
    key = ("signal", quick, scheme, steps, extrapolate)
    if key not in _CACHE:
        st = _base(True, time_scheme=scheme, velocity_extrapolation=extrapolate)
        if not quick:
            st = replace(st, mesh=replace(st.mesh, n_z=2 * st.mesh.n_z, n_y=2 * st.mesh.n_y))
        T = st.period
        n_per = 4 if quick else 5       # the gap amplitude settles within 3 periods
        st = replace(st, flow=replace(st.flow, dt=T / steps), t_end=n_per * T + 1e-9, record_from=(n_per - 2) * T,
                     fields_every=0, n_x_out=5, n_angle_out=13)
        U = default_speed(st)
        amp = 0.2
        c0 = time.process_time()
        m = run_settings(st, _uniform_sine_inlet(U, amp, T))
        cpu = time.process_time() - c0
        s = m["_series"]
        t = s["times"]
        last = t > t[-1] - T * (1 + 1e-9) + 1e-12
        rho_gap = np.mean(s["density_gap"], axis=1)               # over the width, mid-plane y = 0
        a, ph, mean = _harmonic(t[last], rho_gap[last], T)
        # transit time inlet -> gap along the centre line, mean velocity of the last period
        g = st.geometry
        th = np.asarray(s["roll_angle"])
        uz = np.mean(s["velocity_z_mid"][last], axis=0)[:, s["velocity_z_mid"].shape[2] // 2]
        z = g.z_gap - g.radius * np.sin(th)
        order = np.argsort(z)
        transit = float(np.trapezoid(1.0 / uz[order], z[order])) + (float(z.min()) - g.z_in) / max(float(uz[-1]),
                                                                                                   1e-12)
        rg = s["density_gap"][last]                                  # (steps, x) on a grid symmetric in x
        asym = float(np.max(np.max(np.abs(rg - rg[:, ::-1]), axis=1) / np.mean(rg, axis=1)))
        _CACHE[key] = {"st": st, "metrics": m, "amplitude": a, "phase_rad": ph, "mean": mean, "cpu_s": cpu,
                       "inlet_amplitude": amp, "inlet_speed_m_s": U, "transit_s": transit, "width_asymmetry": asym}
    return _CACHE[key]


def signal_scheme(quick: bool) -> tuple[str, int, bool]:
    """(fem.time_scheme, fem.steps_per_period, fem.velocity_extrapolation) of the scene the signal case tests."""
    fs = load_scene(ROOT / "scenes" / f"{SIGNAL_SCENES[0 if quick else 1]}.yaml").fem
    return fs.time_scheme, fs.steps_per_period, fs.velocity_extrapolation


def case_inlet_signal_survival(quick: bool = False) -> dict:
    """A width-uniform periodic inlet u_z = U (1 + 0.2 sin(2πt/T_S)) (the scenes' model, the quick domain; full: its
    mesh refined by 2, :func:`_signal_run`): the first harmonic of the gap density (width mean on the mid-plane,
    fit at T_S over the last period with a linear trend) with the scene's time scheme and step (:func:`signal_scheme`:
    scenes/b050h_quick.yaml, full: b050h_standard.yaml) against the same scheme at half (quick) or a quarter (full)
    of its step, within 10 %.  Alongside, at T_S/24: BDF2 with the lagged u_n (u* is unstable there) and backward
    Euler.
    Recorded per run: the amplitude ratio to the reference, the same ratio per screw period of travel
    ((A/A_ref)^(T_S/t_transit), t_transit = ∫dz/u_z on the centre line), and the damping |amplification|^N a scheme
    applies to a pure oscillation over one period of N steps (time_scheme.oscillation_amplification).  The SUPG τ
    contains 2/Δt, so the reference is the same scheme at a finer step, not a step-independent limit."""
    scheme, steps, extrapolate = signal_scheme(quick)
    n_ref = SIGNAL_REFERENCE_REFINEMENT[0 if quick else 1] * steps
    runs = {"chosen": _signal_run(quick, scheme, steps, extrapolate),
            "bdf2": _signal_run(quick, "bdf2", 24), "euler": _signal_run(quick, "euler", 24),
            "reference": _signal_run(quick, scheme, n_ref, extrapolate)}
    ref = runs["reference"]
    T = ref["st"].period
    par = {"inlet_amplitude": ref["inlet_amplitude"], "inlet_speed_m_s": ref["inlet_speed_m_s"],
           "period_s": T, "scene": SIGNAL_SCENES[0 if quick else 1],
           "chosen_scheme": f"{scheme}, T_S/{steps}, " + ("u*" if extrapolate else "u_n"),
           "reference_steps_per_period": n_ref, "velocity_degree": ref["st"].flow.velocity_degree,
           "mesh_nz_ny_nx": [ref["st"].mesh.n_z, ref["st"].mesh.n_y, ref["st"].mesh.n_x],
           "transit_time_s": ref["transit_s"], "transit_over_period": ref["transit_s"] / T,
           "quick": quick, "n_periods": round(ref["st"].t_end / T)}
    for name, r in runs.items():
        ratio = r["amplitude"] / ref["amplitude"]
        par[f"{name}_amplitude"] = r["amplitude"]
        par[f"{name}_mean_gap_density"] = r["mean"]
        par[f"{name}_phase_rad"] = r["phase_rad"]
        par[f"{name}_cpu_s"] = r["cpu_s"]
        par[f"{name}_step_cuts"] = r["metrics"]["step_cuts"]
        par[f"{name}_gap_density_width_asymmetry_max"] = r["width_asymmetry"]   # max |ρ(x) − ρ(−x)| / mean
        if name != "reference":
            par[f"{name}_amplitude_over_reference"] = ratio
            par[f"{name}_damping_per_period_measured"] = ratio ** (T / r["transit_s"]) if ratio > 0 else 0.0
    for name, n in (("bdf2", 24), ("euler", 24), ("chosen", steps)):
        par[f"{name}_damping_per_period_theory"] = oscillation_amplification(n, "euler" if name == "euler" else "bdf2")
    par["cpu_s_total"] = float(sum(r["cpu_s"] for r in runs.values()))
    return _case("inlet_signal_survival", "gap_density_amplitude", "1 (relative density)", ref["amplitude"],
                 runs["chosen"]["amplitude"], 0.10, par)


def run_cases(quick: bool = False) -> list[dict]:
    cases = [case_die_compaction_density_curve(quick), case_mass_balance_steady(quick),
             case_uniform_inlet_width_symmetry(quick)]
    cases += case_johanson_peak_pressure_ratio(quick)
    cases.append(case_mesh_convergence_peak_pressure(quick))
    cases += case_inlet_period_in_nip(quick)
    cases.append(case_mass_balance_periodic(quick))
    cases.append(case_mass_balance_tiny_nip(quick))
    cases.append(case_inlet_signal_survival(quick))
    return cases
