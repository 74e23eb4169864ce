"""FEM flow on the tiny scene's nip (docs/notes/2026-12-fem-flow-history.md, "Mass" and "The ceiling"): cut at a 45° roll angle, with a
uniform feed at the mass-balance ribbon density 0.65, it reaches its steady state within three screw periods with the
inlet mass rate equal to the outlet mass rate and no density clipping; the full tiny domain (from 76°) packs to full
density upstream of the gap, and balances its mass only because the density ceiling keeps the mass pressed past it
(with the clip at 0.99 it lost 40 % of the feed)."""
import math
from dataclasses import replace

import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")


def test_tiny_nip_from_45_degrees_balances_mass():
    from fem.feeds import uniform_inlet
    from fem.nip_run import run_settings
    from fem.scene_settings import default_speed, settings_from_scene
    from pipeline.scene import load_scene
    st = settings_from_scene(load_scene("scenes/tiny.yaml"))
    g = st.geometry
    geo = replace(g, z_in=g.z_gap - g.radius * math.sin(math.radians(45.0)))
    st = replace(st, geometry=geo, mesh=replace(st.mesh, n_z=8), t_end=3 * st.period, ribbon_density_target=0.65,
                 fields_every=0, n_x_out=5, n_angle_out=9, z_cg=None)       # fed on the 45° plane itself
    U = default_speed(st)
    m = run_settings(st, uniform_inlet(U))
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    assert qi == pytest.approx(st.flow.inlet_density * U * float(geo.area(geo.z_in)), rel=1e-9)   # the prescribed feed
    assert abs(qo - qi) / qi < 0.01
    assert abs(m["mass_storage_rate_last_period"]) < 0.01 * qi
    assert m["mass_clipped_rate_last_period"] == 0.0 and m["density_clipped_high"] == 0
    # the ribbon leaves at the roll speed: its density is the mass-balance value ρ_in Q / (g w_R ω_R R)
    assert np.isclose(m["ribbon_density_estimate"], 0.65, rtol=1e-9)
    assert m["ribbon_density_mean"] == pytest.approx(0.65, rel=0.05)


@pytest.mark.slow
def test_full_tiny_nip_balances_mass_with_the_conserving_ceiling():
    """The whole tiny domain, its CG field's mean feed as a uniform inlet (3.69e-5 m³/s, mass-balance ribbon density
    0.65), 12 screw periods: the outflow equals the inflow within 1 % over the last period, nothing is clipped, the
    gap compacts, and the mass the ceiling moved is reported (> 1 % here: the plug upstream of the gap sits at the
    ceiling)."""
    from fem.feeds import uniform_inlet
    from fem.nip_run import run_settings
    from fem.scene_settings import settings_from_scene
    from pipeline.scene import load_scene
    st = settings_from_scene(load_scene("scenes/tiny.yaml"))
    assert st.flow.ceiling_mode == "conserve" and st.flow.density_ceiling == 0.999      # the scene defaults
    g = replace(st.geometry, z_in=st.z_cg)               # the whole domain from z1, fed there
    U = 3.69e-5 / float(g.area(g.z_in))
    st = replace(st, geometry=g, mesh=replace(st.mesh, n_z=max(4, math.ceil((g.z_gap - g.z_in) / 0.004))),
                 z_cg=None, t_end=12 * st.period, t_max=None, fields_every=0, n_x_out=5, n_angle_out=9)
    m = run_settings(st, uniform_inlet(U))
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    assert abs(qo - qi) / qi < 0.01 and abs(m["mass_storage_rate_last_period"]) < 0.01 * qi
    assert abs(m["mass_clipped_rate_last_period"]) < 1e-3 * qi
    # the gap compacts (with the clip at 0.99 its centre line fell to 0.2-0.4, below what the feed needs); the
    # section mean is the mass-balance value by the balance above (u_z = ω_R R on the whole outlet)
    assert m["ribbon_density_mean"] > 1.5 * st.flow.inlet_density
    assert m["mass_moved_rate_last_period"] > 0.01 * qi
    assert any("moved" in msg for msg in m["solver_messages"])


@pytest.mark.parametrize("extra_steps", [0.0, 0.4])
def test_last_period_budget_closes_while_filling(extra_steps):
    """metrics.json's last-period rates close the discrete budget in − out = storage + clipped to round-off, also
    in a transient (1.5 periods from ρ_in: 7 % of the inflow stored); the storage once started from the window's
    first step and missed one step (residual 1.4 % of the inflow here).  With an end 0.4 steps past a whole step
    the run ends on a short step; the period means once weighted it as a whole one."""
    from fem.feeds import uniform_inlet
    from fem.nip_run import run_settings
    from fem.scene_settings import default_speed, settings_from_scene
    from pipeline.scene import load_scene
    st = settings_from_scene(load_scene("scenes/tiny.yaml"))
    g = st.geometry
    geo = replace(g, z_in=g.z_gap - g.radius * math.sin(math.radians(45.0)))
    st = replace(st, geometry=geo, mesh=replace(st.mesh, n_z=8), t_end=1.5 * st.period + extra_steps * st.flow.dt,
                 ribbon_density_target=0.65, fields_every=0, n_x_out=5, n_angle_out=9, z_cg=None)
    m = run_settings(st, uniform_inlet(default_speed(st)))
    qi, qo = m["mass_in_last_period"], m["mass_out_last_period"]
    stored, clipped = m["mass_storage_rate_last_period"], m["mass_clipped_rate_last_period"]
    assert stored > 0.03 * qi                                   # still filling: the test has something to close
    assert abs(qi - qo - stored - clipped) < 1e-9 * qi
