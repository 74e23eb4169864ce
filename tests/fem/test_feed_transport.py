"""The feed carried from the CG plane to an inlet on the rolls, the periodic criterion, the domain-mass estimates."""
import math

import numpy as np
import pytest

from fem.flow.feed_transport import carried_inlet, section_rate
from fem.nip_estimates import domain_mass_estimates
from fem.flow.march import map_changes, settled_run
from fem.scene_settings import FEMSettings
from meshes.nip_mesh import NipGeometry

T = 1.25
GEO_CG = NipGeometry(d_roll=0.10, w_roll=0.038, gap=0.006, w_chamber=0.06, z_in=0.0585, z_gap=0.11681)


def geo_at(theta_deg):
    z_in = GEO_CG.z_gap - GEO_CG.radius * math.sin(math.radians(theta_deg))
    return NipGeometry(d_roll=0.10, w_roll=0.038, gap=0.006, w_chamber=0.06, z_in=z_in, z_gap=0.11681)


def pattern(points, t):
    """A CG-like field: u_z grows with y, a travelling wave over x at the screw period."""
    p = np.asarray(points, float)
    out = np.zeros((len(p), 3))
    out[:, 2] = 0.006 * (1 + 0.5 * p[:, 1] / 0.03) * (1 + 0.3 * np.sin(2 * np.pi * t / T - np.pi * p[:, 0] / 0.038))
    out[:, 1] = 0.001
    return out


def test_carried_feed_keeps_the_volume_rate_and_moves_the_phase():
    geo = geo_at(35.0)
    f, tr = carried_inlet(pattern, geo, GEO_CG.z_in, T)
    q_cg = section_rate(pattern, GEO_CG, GEO_CG.z_in, T)
    q_in = section_rate(f, geo, geo.z_in, T)
    assert q_in == pytest.approx(q_cg, rel=1e-9)                 # the flux is carried whole
    # the transit time is the swept volume over the flux
    zz = np.linspace(GEO_CG.z_in, geo.z_in, 4001)
    vol = np.trapezoid(2 * geo.half_height(zz) * geo.w_roll, zz)
    assert tr.transit_s == pytest.approx(vol / q_cg, rel=1e-4)
    # a streamline keeps its relative height and arrives τ later, faster by the section ratio
    eta, x, t = 0.4, 0.01, 0.37
    here = f(np.array([[x, eta * tr.h_in, geo.z_in]]), t)[0]
    there = pattern(np.array([[x, eta * tr.h_cg, GEO_CG.z_in]]), t - tr.transit_s)[0]
    assert here == pytest.approx(tr.area_ratio * there)
    assert tr.area_ratio == pytest.approx(GEO_CG.half_height(GEO_CG.z_in) / geo.half_height(geo.z_in))


def test_an_inlet_at_the_cg_plane_is_left_alone():
    f, tr = carried_inlet(pattern, GEO_CG, GEO_CG.z_in, T)
    assert f is pattern and tr.transit_s == 0.0 and tr.area_ratio == 1.0


def test_inlet_upstream_of_the_cg_plane_is_refused():
    with pytest.raises(ValueError, match="upstream"):
        carried_inlet(pattern, GEO_CG, GEO_CG.z_in + 0.01, T)


def _budget(storages, changes):
    return [{"period": k + 1, "storage_over_inflow": s, "ribbon_map_change": c}
            for k, (s, c) in enumerate(zip(storages, changes))]


def test_one_lucky_period_does_not_stop_the_march():
    st = FEMSettings(periodic_tolerance=0.01, periodic_map_tolerance=0.01)
    assert not settled_run(_budget([None, 0.2, 0.001], [None, 0.3, 0.002]), st)      # one good period
    assert not settled_run(_budget([None, 0.001, 0.05], [None, 0.002, 0.002]), st)   # good, then storing again
    assert not settled_run(_budget([None, 0.001, 0.001], [None, 0.002, 0.05]), st)   # map still changing
    assert settled_run(_budget([None, 0.2, 0.001, 0.0005], [None, 0.3, 0.004, 0.001]), st)


def test_map_change_compares_whole_periods():
    n, nx = 8, 5
    t = np.arange(1, 4 * n + 1) * (T / n)
    phase = 2 * np.pi * t / T
    periodic = np.sin(phase)[:, None] * np.ones(nx)
    ch = map_changes(t, periodic, T)
    assert set(ch) == {2, 3, 4} and max(ch.values()) < 1e-12                       # a periodic map: no change
    grow = periodic + (t / T)[:, None]
    assert all(v > 0.1 for v in map_changes(t, grow, T).values())


def test_no_slip_mass_lies_between_the_cold_start_and_a_full_domain():
    geo = geo_at(35.0)
    e = domain_mass_estimates(geo, rho_gap=0.6, rho_in=0.3, johanson_alpha=math.radians(12.0))
    assert e["cold_start"] < e["no_slip"] < e["cold_start"] / 0.3
    # a feed the nip passes at the inlet density needs no compaction: the no-slip mass is the cold start
    low = domain_mass_estimates(geo, rho_gap=0.3, rho_in=0.3)     # H cos θ ≥ δ_min on the rolls
    assert low["no_slip"] == pytest.approx(low["cold_start"], rel=2e-3)
    # Johanson's slip region sits at rho_alpha, which J2's no-slip law carries to rho_gap at the gap
    s = geo.gap / geo.d_roll
    g = lambda t: (1 + s - np.cos(t)) * np.cos(t)  # noqa: E731
    assert e["johanson_rho_alpha"] * g(math.radians(12.0)) / g(0.0) == pytest.approx(0.6)
