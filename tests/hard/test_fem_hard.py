"""Hard cases of the FEM nip flow on a coarse mesh (the CI geometry of fem.verify: the last 2 cm before the gap, 6x2x3
Q1 hexahedra, T_S/24 steps). Each asserts a conservation law, a physical bound or trend, or a clear error.

Discrete mass bookkeeping used below (fem/flow/solver.py): the density step n → n+1 uses the velocity of step n,
whose inflow is the inlet rate recorded at step n; the outflow ρ u_z at the outlet has u_z = ω_R R fixed, so

    M_{n+1} − M_n = Δt (in_n − out_{n+1}) − clipped_{n+1}     exactly,

clipped the mass the clip of ρ to [ρ_floor, ρ_ceiling] removed in that step (reported per step).
"""
import re

import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from fem.dpc import dpc_parameters, load_table  # noqa: E402
from fem.flow import FlowSettings, InletOverfeedError  # noqa: E402
from fem.feeds import uniform_inlet  # noqa: E402
from fem.nip_run import run_settings  # noqa: E402
from fem.scene_settings import FEMSettings, default_speed  # noqa: E402
from meshes.nip_mesh import NipGeometry, NipMeshParams  # noqa: E402

GEO = NipGeometry(z_in=0.19)
T_S = 1.25
DT = T_S / 24


def _settings(n_steps=6, target=0.6, **flow):
    return FEMSettings(geometry=GEO, mesh=NipMeshParams(n_z=6, n_y=2, n_x=3),
                       flow=FlowSettings(dt=DT, **flow), n_x_out=5, n_angle_out=9,
                       t_end=n_steps * DT, ribbon_density_target=target)


U0 = default_speed(_settings())


def _mass_residual(s, dt=DT, clip=False):
    """max_n |M_{n+1} − M_n − Δt (in_n − out_{n+1}) [+ clipped_{n+1}]| relative to one step's inflow."""
    dM = np.diff(s["mass_total"])
    flux = dt * (s["mass_in"][:-1] - s["mass_out"][1:])
    if clip:
        flux = flux - s["clipped_mass"][1:]         # the mass the density clip removed (the scheme's only sink)
    return float(np.max(np.abs(dM - flux)) / (dt * np.max(s["mass_in"])))


def _finite(m):
    s = m["_series"]
    return all(np.all(np.isfinite(s[k])) for k in ("pressure_upper", "pressure_lower", "density_gap", "mass_total"))


def test_density_approaching_one_stays_below_the_ceiling_and_clipping_is_reported():
    """Feed at ρ_in = 0.95 aiming at a ribbon of 0.99 with the ceiling at 0.9999: the DPC at ρ → 1 is steep (cap
    pressure P_b 1.4 GPa at 0.9999) but the flow solves; ρ never reaches 1, the peak roll pressure is finite and far
    above the one of a ρ_in = 0.3 feed; the mass pressed past the ceiling moves to the neighbours where they have
    room (the default ceiling_mode "conserve"), the rest is clipped, counted, and the mass the clip removes is
    reported; with ceiling_mode "clip" more is removed."""
    p = dpc_parameters(np.array([0.9, 0.99, 0.9999]), load_table())
    assert np.all(np.isfinite(p.Pb)) and np.all(np.diff(p.Pb) > 0) and np.all(p.B > 0)
    dense = run_settings(_settings(inlet_density=0.95, density_ceiling=0.9999, target=0.99), uniform_inlet(
        default_speed(_settings(inlet_density=0.95, density_ceiling=0.9999, target=0.99))))
    loose = run_settings(_settings(), uniform_inlet(U0))
    s = dense["_series"]
    assert _finite(dense) and dense["step_cuts"] == 0
    assert s["rho_max"].max() <= 0.9999 and s["rho_min"].min() >= 0.05
    assert dense["peak_pressure_Pa"] > 10 * loose["peak_pressure_Pa"] > 0
    assert dense["density_clipped_high"] > 0       # the feed does press nodes against the ceiling ...
    assert _mass_residual(s) > 1e-3                 # ... which breaks the plain bookkeeping,
    # the reported clipped mass accounts for most of it; not all (3 % of a step's inflow is left here): the density
    # solve lets the unclipped ρ* leave through the outlet, the recorded outflow uses the clipped ρ (outlet nodes
    # are the densest, the first clipped)
    assert _mass_residual(s, clip=True) < 0.5 * _mass_residual(s)
    assert _mass_residual(loose["_series"]) < 1e-6 and loose["density_clipped_high"] == 0
    # the same feed with the ceiling's mass moved to the neighbours instead of removed (fem/flow/ceiling.py, the
    # default): less is clipped, what moved is reported, the bound holds
    st_clip = _settings(inlet_density=0.95, density_ceiling=0.9999, target=0.99, ceiling_mode="clip")
    clipped = run_settings(st_clip, uniform_inlet(default_speed(st_clip)))["_series"]
    assert np.sum(s["clipped_mass"]) < np.sum(clipped["clipped_mass"]) and np.sum(clipped["moved_mass"]) == 0
    assert np.sum(s["moved_mass"]) > 0 and s["rho_max"].max() <= 0.9999


def test_roll_friction_0_8_converges_and_obeys_coulomb():
    """μ_roll = 0.8 (twice the scenes'): converges without step cuts; the friction torque on a roll is bounded by
    Coulomb, |T| ≤ μ R ∫ p dA ≤ μ R F_y / cos θ_max; the nip angle and the peak pressure grow with μ (Johanson:
    more wall friction drags material in from further upstream)."""
    lo = run_settings(_settings(), uniform_inlet(U0))
    hi = run_settings(_settings(roll_friction=0.8), uniform_inlet(U0))
    assert _finite(hi) and hi["step_cuts"] == 0 and hi["density_clipped_low"] == hi["density_clipped_high"] == 0
    theta_max = np.arcsin((GEO.z_gap - max(GEO.z_in, GEO.z_meet)) / GEO.radius)
    bound = 0.8 * GEO.radius * abs(hi["roll_force_upper_N"][1]) / np.cos(theta_max)
    assert 0 < abs(hi["roll_torque_upper_Nm"]) <= bound
    assert hi["nip_angle_deg"] > lo["nip_angle_deg"]
    assert hi["peak_pressure_Pa"] > lo["peak_pressure_Pa"]
    assert _mass_residual(hi["_series"]) < 1e-6


def test_step_in_the_inlet_velocity_is_causal_and_conserves_mass():
    """u_in jumps from U to 1.5 U at t = 4 Δt: up to the step the run equals the unstepped one to round-off
    (causality), the inflow jumps by exactly 1.5, Newton needs no step cut, ρ stays in bounds unclipped, the mass
    bookkeeping holds across the jump, and afterwards the nip holds more mass and presses harder than without it."""
    t_step = 4 * DT - 1e-9

    def stepped(points, t):
        out = np.zeros((len(points), 3))
        out[:, 2] = U0 * (1.0 if t < t_step else 1.5)
        return out

    a = run_settings(_settings(n_steps=8), uniform_inlet(U0))["_series"]
    m = run_settings(_settings(n_steps=8), stepped)
    b = m["_series"]
    before = b["times"] < t_step
    assert before.sum() == 3 and (~before).sum() == 5
    for k in ("mass_total", "peak_pressure", "mass_out"):
        np.testing.assert_allclose(b[k][before], a[k][before], rtol=1e-9, err_msg=k)
    assert b["mass_in"][~before] / a["mass_in"][~before] == pytest.approx(1.5, rel=1e-9)
    assert m["step_cuts"] == 0 and m["density_clipped_low"] == m["density_clipped_high"] == 0
    assert _mass_residual(b) < 1e-6
    assert np.all(b["mass_total"][~before][1:] > a["mass_total"][~before][1:])
    assert b["peak_pressure"][-1] > a["peak_pressure"][-1]


def test_zero_velocity_patch_starves_its_side_of_the_ribbon():
    """u_in = 0 on the inlet nodes with x < −w/4 (the A side): the inflow is the integral of the remaining
    velocity, the flow solves with ρ above the floor (no clipping), mass is conserved, and the ribbon is less
    dense on the starved side A than on B."""
    w = GEO.w_roll

    def patch(points, t):
        out = np.zeros((len(points), 3))
        out[:, 2] = np.where(points[:, 0] < -0.25 * w, 0.0, U0)
        return out

    full = run_settings(_settings(), uniform_inlet(U0))
    m = run_settings(_settings(), patch)
    s = m["_series"]
    assert _finite(m) and m["step_cuts"] == 0 and m["density_clipped_low"] == 0
    assert 0.6 * full["inlet_volume_rate_m3_s"] < m["inlet_volume_rate_m3_s"] < 0.9 * full["inlet_volume_rate_m3_s"]
    assert _mass_residual(s) < 1e-6
    assert s["density_A"][-1] < s["density_B"][-1] - 0.01
    assert s["rho_min"].min() < full["_series"]["rho_min"].min()    # the starved region thins out
    assert abs(full["_series"]["density_A"][-1] - full["_series"]["density_B"][-1]) < 1e-6   # symmetric without


def test_inlet_flow_far_beyond_the_gap_is_refused_before_solving():
    """Ten times the default feed needs a ribbon density of ~5.5 at the roll speed: refused with the numbers (feed,
    needed density, roll speed, gap, ceiling) and what to change, before the mesh is solved on."""
    with pytest.raises(InletOverfeedError) as err:
        run_settings(_settings(), uniform_inlet(10 * U0))
    msg = str(err.value)
    q, rho_in, need, v_roll = (float(x) for x in re.search(
        r"inlet feed ([0-9.e+-]+) m\^3/s at relative density ([0-9.]+) needs a ribbon density of ([0-9.]+) at the "
        r"roll speed ([0-9.e+-]+) m/s", msg).groups())
    assert need == pytest.approx(rho_in * q / (GEO.gap * GEO.w_roll * v_roll), rel=1e-3)   # mass balance, eq. in msg
    assert need > 5 and v_roll == pytest.approx(_settings().flow.omega_roll * GEO.radius, rel=1e-3)
    assert "ceiling 0.99" in msg and "gap 0.002 m" in msg and "lower the inlet velocity or raise the roll speed" in msg
