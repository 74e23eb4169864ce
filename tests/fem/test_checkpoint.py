"""FEM checkpoint/restart and the march to the periodic state (fem/flow/checkpoint.py, fem.nip_run.run_settings).

On the tiny scene's nip cut at 45° (tests/fem/test_flow_tiny_nip.py: steady within three periods): a run stopped
after one period and resumed from its checkpoint repeats the uninterrupted two-period run; a checkpoint of another
problem is not used; a malformed one is a clear error; with t_max the march stops when the stored mass changes by
less than the tolerance over a period, and there the outflow equals the inflow (mass conservation)."""
import math
from dataclasses import replace

import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

from fem.flow.march import period_budget

pytest.importorskip("dolfinx_solver")


def _settings(**kw):
    from fem.scene_settings import settings_from_scene
    from pipeline.scene import load_scene
    st = settings_from_scene(load_scene("scenes/tiny.yaml"))
    g = st.geometry
    geo = replace(g, z_in=g.z_gap - g.radius * math.sin(math.radians(45.0)))
    return replace(st, geometry=geo, mesh=replace(st.mesh, n_z=8), ribbon_density_target=0.65, fields_every=0,
                   n_x_out=5, n_angle_out=9, **kw)


def _run(st, outdir, inlet_id="uniform-test"):
    from fem.feeds import uniform_inlet
    from fem.nip_run import run_settings
    from fem.scene_settings import default_speed
    return run_settings(st, uniform_inlet(default_speed(st)), outdir=outdir, inlet_id=inlet_id)


def test_period_budget_of_a_linear_fill():
    """Constant inflow q, outflow q/2, stored mass growing at q/2: storage/inflow = 1/2 in every period."""
    T, n = 0.5, 10
    t = np.arange(1, 3 * n + 1) * T / n
    q = 2.0
    b = period_budget(t, np.full_like(t, q), np.full_like(t, q / 2), 1.0 + q / 2 * t, np.zeros_like(t), T)
    assert [p["period"] for p in b] == [1, 2, 3]
    assert b[0]["storage_over_inflow"] is None            # its start (t = 0) is not recorded
    for p in b[1:]:
        assert p["storage_over_inflow"] == pytest.approx(0.5, rel=1e-12)
        assert p["outflow_over_inflow"] == pytest.approx(0.5, rel=1e-12)
        assert "moved_over_inflow" not in p
    # the mass the conserving ceiling moved, per step: reported over the period's inflow (q T), not a budget term
    mv = period_budget(t, np.full_like(t, q), np.full_like(t, q / 2), 1.0 + q / 2 * t, np.zeros_like(t), T,
                       moved=np.full_like(t, 0.01 * q * T / n))
    assert [p["moved_over_inflow"] for p in mv] == pytest.approx([0.01] * 3, rel=1e-12)
    assert [p["storage_over_inflow"] for p in mv[1:]] == pytest.approx([0.5, 0.5], rel=1e-12)


def test_resume_repeats_the_uninterrupted_run(tmp_path):
    st = _settings()
    T = st.period
    full = _run(replace(st, t_end=2 * T), tmp_path / "full")
    first = _run(replace(st, t_end=T), tmp_path / "split")
    assert (tmp_path / "split" / "checkpoint.npz").exists() and first["resumed_from_t_s"] is None
    second = _run(replace(st, t_end=2 * T), tmp_path / "split")
    assert second["resumed_from_t_s"] == pytest.approx(T, rel=1e-9)
    assert any("resumed from the checkpoint" in s for s in second["solver_messages"])
    a, b = full["_series"], second["_series"]
    assert len(a["times"]) == len(b["times"])
    for k in ("times", "mass_in", "mass_out", "mass_total", "density_gap", "pressure_upper", "force_lower"):
        scale = float(np.max(np.abs(a[k]))) or 1.0
        assert np.max(np.abs(a[k] - b[k])) <= 1e-8 * scale, k


def test_checkpoint_of_another_problem_is_not_used(tmp_path):
    st = _settings()
    _run(replace(st, t_end=st.period), tmp_path)
    other = replace(st, flow=replace(st.flow, roll_friction=0.3), t_end=2 * st.period)
    m = _run(other, tmp_path)
    assert m["resumed_from_t_s"] is None
    assert any("another problem" in s for s in m["solver_messages"])
    # another inlet is another problem too
    m = _run(replace(st, t_end=2 * st.period), tmp_path, inlet_id="another inlet")
    assert m["resumed_from_t_s"] is None


def test_malformed_checkpoint_is_a_clear_error(tmp_path):
    from fem.flow.checkpoint import FEMCheckpointError
    (tmp_path / "checkpoint.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(FEMCheckpointError, match="checkpoint.npz: cannot be read"):
        _run(replace(_settings(), t_end=0.1), tmp_path)


def test_march_to_the_periodic_state_stops_there_and_balances_mass(tmp_path):
    st = _settings()
    T = st.period
    m = _run(replace(st, t_end=T, t_max=8 * T, periodic_tolerance=0.01), tmp_path)
    ps = m["periodic_state"]
    assert ps["reached"] and ps["t_reached_s"] is not None and ps["t_reached_s"] < 8 * T - 1e-9
    last = m["period_budget"][-1]
    assert abs(last["storage_over_inflow"]) < 0.01
    # conservation: in the periodic state what comes in goes out (no clipping on this nip)
    assert last["clipped_over_inflow"] == 0.0
    assert abs(last["outflow_over_inflow"] - 1.0) < 0.02
    # two consecutive periods met the criterion (storage and ribbon map), and the march stopped at the first such pair
    def ok(b):
        return (b["storage_over_inflow"] is not None and abs(b["storage_over_inflow"]) < 0.01
                and b["ribbon_map_change"] is not None and b["ribbon_map_change"] < st.periodic_map_tolerance)
    budget = m["period_budget"]
    assert ok(budget[-1]) and ok(budget[-2])
    assert len(budget) == 3 or not ok(budget[-3])
    # rerun: the checkpoint is at the periodic state already, nothing more is marched
    again = _run(replace(st, t_end=T, t_max=8 * T, periodic_tolerance=0.01), tmp_path)
    assert again["resumed_from_t_s"] == pytest.approx(ps["t_reached_s"], rel=1e-12)
    assert again["periodic_state"]["reached"] and again["t_end_s"] == pytest.approx(ps["t_reached_s"], rel=1e-12)
