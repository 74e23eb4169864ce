"""FEM flow: verification cases (quick variants of fem.verify) and input errors."""
import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from fem import verify  # noqa: E402
from fem.flow import FlowSettings, FlowSettingsError, InletOverfeedError  # noqa: E402


def _check(case):
    assert set(case) == {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed",
                         "parameters"}
    assert case["passed"], case


def test_die_column_follows_direct_integration():
    _check(verify.case_die_compaction_density_curve(quick=True))


def test_die_column_reduced_integration_is_wrong():
    # the reason the flow uses quadrature degree 4 on Q2 hexahedra: 2x2x2 Gauss points allow hourglass modes
    assert not verify.case_die_compaction_density_curve(quick=True, qdeg=2)["passed"]


def test_bad_settings_name_the_parameter():
    with pytest.raises(FlowSettingsError, match="density_floor"):
        FlowSettings(density_floor=0.4)
    with pytest.raises(FlowSettingsError, match="roll_friction"):
        FlowSettings(roll_friction=-1)
    with pytest.raises(FlowSettingsError, match="outlet"):
        FlowSettings(outlet="open")


def test_overfeed_is_reported_before_solving():
    from fem.dpc import load_table
    from fem.flow import NipFlow
    from fem.flow.inlet import check_feed
    from fem.feeds import uniform_inlet
    from meshes.nip_mesh import NipGeometry, NipMeshParams, build_nip_mesh
    geo = NipGeometry(z_in=0.19)
    mesh, ft = build_nip_mesh(geo, NipMeshParams(n_z=6, n_y=2, n_x=3))
    # ribbon density 1.2 needed at the roll speed: impossible
    a_in = float(geo.area(geo.z_in))
    s = FlowSettings()
    U = 1.2 * geo.gap * geo.w_roll * s.omega_roll * geo.radius / (s.inlet_density * a_in)
    fl = NipFlow(mesh, ft, geo, s, load_table(), uniform_inlet(U))
    with pytest.raises(InletOverfeedError, match=r"ribbon density of 1\.[0-9]+ .*ceiling 0.99"):
        check_feed(fl, [0.0])
    assert not fl.started


@pytest.mark.slow
def test_steady_uniform_cases():
    for c in (verify.case_mass_balance_steady(True), verify.case_uniform_inlet_width_symmetry(True)):
        _check(c)


@pytest.mark.slow
def test_periodic_inlet_period_in_nip():
    for c in verify.case_inlet_period_in_nip(True):
        _check(c)


@pytest.mark.slow
def test_periodic_state_mass_balance():
    # the same periodic-inlet run (cached in fem.verify): mass conservation over the last screw period, with the
    # storage rate and the density clip below 1 % of the inflow (periodic steady state, not a cancellation)
    c = verify.case_mass_balance_periodic(True)
    _check(c)
    assert abs(c["parameters"]["clipped_rate_over_inflow"]) < 0.01
    assert abs(c["parameters"]["storage_rate_over_inflow"]) < 0.01


def test_settings_from_scene_maps_the_b050h_values():
    from pipeline.scene import load_scene
    from fem.scene_settings import settings_from_scene
    sc = load_scene("scenes/b050h_paper.yaml")
    st = settings_from_scene(sc)
    g = st.geometry
    assert (g.d_roll, g.w_roll, g.gap, g.w_chamber) == (0.10, 0.038, 0.002, 0.06)
    assert st.z_cg == pytest.approx(sc.device.planes.z1) and g.z_gap == pytest.approx(sc.device.planes.z4)
    # the inlet on the rolls at fem.inlet_angle, fed from the CG plane z1
    assert g.z_in == pytest.approx(g.z_gap - g.radius * np.sin(np.radians(sc.fem.inlet_angle)))
    assert st.flow.omega_roll == pytest.approx(6 * 2 * np.pi / 60)
    assert st.flow.roll_friction == pytest.approx(0.4) and st.flow.inlet_density == pytest.approx(0.30)
    assert st.period == pytest.approx(1.25)
    assert st.flow.dt == pytest.approx(st.period / sc.fem.steps_per_period)
