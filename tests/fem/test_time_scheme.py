"""The density time scheme (fem/flow/time_scheme.py, fem/flow/solver.py): the variable-step BDF2 coefficients, the
history through step changes and step cuts, the mass budget under BDF2, and the periodic inlet signal at the gap
(fem.verify.case_inlet_signal_survival, quick variant) nearer the fine-step reference under BDF2 than under Euler."""
import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

from fem.flow.time_scheme import EULER, OMEGA_MAX, bdf2_coefficients, extrapolation_factor, oscillation_amplification


def test_bdf2_coefficients_constant_step_and_fallbacks():
    assert bdf2_coefficients(0.1, 0.1) == pytest.approx((1.5, -2.0, 0.5), rel=1e-14)
    assert bdf2_coefficients(0.1, None) == EULER and bdf2_coefficients(0.1, 0.0) == EULER
    assert bdf2_coefficients(1.01 * OMEGA_MAX, 1.0) == EULER          # beyond zero stability: backward Euler
    assert extrapolation_factor(0.1, None) == 0.0 and extrapolation_factor(0.2, 0.1) == pytest.approx(2.0)


@pytest.mark.parametrize("omega", [0.25, 0.5, 1.0, 1.7, 2.0, OMEGA_MAX * 0.999])
def test_bdf2_is_exact_for_quadratics(omega):
    rng = np.random.default_rng(1)
    h_prev = 0.3
    h = omega * h_prev
    t0 = 1.1
    t = np.array([t0 - h_prev, t0, t0 + h])                 # t_{n-1}, t_n, t_{n+1}
    a0, a1, a2 = bdf2_coefficients(h, h_prev)
    assert a0 + a1 + a2 == pytest.approx(0.0, abs=1e-14)
    for _ in range(3):
        c = rng.normal(size=3)
        y = c[0] + c[1] * t + c[2] * t ** 2
        dydt = c[1] + 2 * c[2] * t[2]
        assert (a0 * y[2] + a1 * y[1] + a2 * y[0]) / h == pytest.approx(dydt, rel=1e-12, abs=1e-12)


def test_bdf2_is_second_order_on_variable_steps():
    """y' = −y + cos t over [0, 2] on steps alternating h, 0.6 h: the error falls by ~4 when h halves."""
    def solve(n):
        hs = np.tile([1.0, 0.6], n) * (2.0 / (1.6 * n))
        t, y, y_prev, h_prev = 0.0, 1.0, None, None
        for h in hs:
            a0, a1, a2 = bdf2_coefficients(h, h_prev)
            rhs = np.cos(t + h) - (a1 * y + a2 * (y_prev if y_prev is not None else 0.0)) / h
            y_prev, y = y, rhs / (a0 / h + 1.0)
            t, h_prev = t + h, h
        exact = 0.5 * (np.cos(t) + np.sin(t)) + 0.5 * np.exp(-t)
        return abs(y - exact)
    e = [solve(n) for n in (20, 40, 80)]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all(orders > 1.8), orders


def test_pure_oscillation_damping_per_period():
    assert oscillation_amplification(24, "euler") == pytest.approx((1 + (2 * np.pi / 24) ** 2) ** -12, rel=1e-12)
    assert 0.97 < oscillation_amplification(24, "bdf2") < 0.98


pytest.importorskip("dolfinx_solver")


def _quick_flow(scheme="bdf2"):
    from fem.dpc import load_table
    from fem.flow import FlowSettings, NipFlow
    from fem.feeds import uniform_inlet
    from meshes.nip_mesh import NipGeometry, NipMeshParams, build_nip_mesh
    geo = NipGeometry(z_in=0.19)
    mesh, ft = build_nip_mesh(geo, NipMeshParams(n_z=6, n_y=2, n_x=3))
    a_in = float(geo.area(geo.z_in))
    s = FlowSettings(time_scheme=scheme)
    U = 0.6 * geo.gap * geo.w_roll * s.omega_roll * geo.radius / (s.inlet_density * a_in)
    return NipFlow(mesh, ft, geo, s, load_table(), uniform_inlet(U))


def test_variable_steps_balance_mass():
    """Under BDF2 the recorded stored mass changes by h (in − out) − clipped in every step, also across step-length
    changes (ω = 1/2, 2, 1/4, and 4 > OMEGA_MAX, where the step is Euler)."""
    fl = _quick_flow()
    fl.initialise(0.0)
    dt = fl.s.dt
    fl.step(dt)                 # the first step's start is never recorded (it opens the BDF2 term, solver.py)
    d = fl.diagnostics()
    for h in (dt, dt, 0.5 * dt, 0.5 * dt, dt, 0.25 * dt, dt, dt):
        r = fl.step(h)
        d1 = fl.diagnostics()
        # the recorded mass rates are those of the state after the step (uniform inlet, outlet at the roll speed:
        # the rates the density step used)
        budget = h * (d1["mass_in"] - d1["mass_out"]) - r.clipped_mass
        assert d1["mass_total"] - d["mass_total"] == pytest.approx(budget, rel=1e-9, abs=1e-12 * d1["mass_total"])
        assert fl.h_prev == pytest.approx(h, rel=1e-12)
        d = d1
    # BDF2 was on (E = 0 under Euler), and its term is about ½ the last step's storage, not a lasting offset
    assert fl.mass_history != 0.0 and abs(fl.mass_history) < dt * d["mass_in"]


def test_a_cut_step_repeats_two_half_steps():
    """A Newton failure halves the step: the state and the BDF2 history are those of two explicit half steps (the
    retried step takes ω = 1/2 from the last accepted step, the next one ω = 1)."""
    fl, twin = _quick_flow(), _quick_flow()
    for f in (fl, twin):
        f.initialise(0.0)
        f.step(f.s.dt)
    dt = fl.s.dt
    calls = {"n": 0}
    orig = fl._solve_velocity

    def fail_once(passes):
        calls["n"] += 1
        return (-5, 0) if calls["n"] == 1 else orig(passes)
    fl._solve_velocity = fail_once
    rep = fl.step(dt)
    assert rep.cuts == 1 and fl.h_prev == pytest.approx(0.5 * dt)
    twin.step(0.5 * dt)
    twin.step(0.5 * dt)
    assert fl.t == pytest.approx(twin.t, rel=1e-14)
    for a, b in ((fl.rho, twin.rho), (fl.u, twin.u), (fl.rho_nm1, twin.rho_nm1), (fl.u_nm1, twin.u_nm1)):
        assert np.max(np.abs(a.x.array - b.x.array)) <= 1e-9 * np.max(np.abs(b.x.array))
    assert fl.diagnostics()["mass_total"] == pytest.approx(twin.diagnostics()["mass_total"], rel=1e-12)


@pytest.fixture(scope="module")
def signal_case():
    from fem import verify
    return verify.case_inlet_signal_survival(quick=True), verify._signal_run(True, "bdf2", 24)


def test_bdf2_period_budget_of_the_periodic_inlet(signal_case):
    """Periodic inlet (20 %), BDF2 at T_S/24: over the last whole period the outflow equals the inflow within the
    1 % of the mass-balance cases, the storage is below 1 % and in − out = storage + clipped to round-off."""
    _, run = signal_case
    m = run["metrics"]
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    stored, clipped = m["mass_storage_rate_last_period"], m["mass_clipped_rate_last_period"]
    assert abs(qo - qi) / qi < 0.01 and abs(stored) < 0.01 * qi
    assert abs(qi - qo - stored - clipped) < 1e-9 * qi
    assert run["st"].flow.time_scheme == "bdf2"


def test_bdf2_carries_the_inlet_signal_nearer_the_fine_step_reference(signal_case):
    """The first harmonic of the gap density at T_S/24: BDF2 is nearer the fine-step reference than backward Euler,
    with at most 0.6 of Euler's error (a first-order density step would give ~1)."""
    c, _ = signal_case
    p = c["parameters"]
    ref = p["reference_amplitude"]
    err_bdf2, err_euler = abs(p["bdf2_amplitude"] - ref), abs(p["euler_amplitude"] - ref)
    assert err_bdf2 < 0.6 * err_euler, p
    assert p["bdf2_step_cuts"] == 0 and p["euler_step_cuts"] == 0
    assert p["bdf2_gap_density_width_asymmetry_max"] < 0.01         # Q1 under BDF2 keeps the width symmetry
    assert p["euler_damping_per_period_theory"] == pytest.approx(0.4514, abs=1e-4)
    # the quick scene's scheme and step (scenes/b050h_quick.yaml) is within the case's 10 % of its half-step value
    assert abs(p["chosen_amplitude"] - ref) < 0.10 * ref and p["chosen_step_cuts"] == 0
