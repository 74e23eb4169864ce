"""fem.noise_band: the FEM rerun on each jackknife replicate of the harmonic inlet, and the band from them."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import fem.noise_band as nb
from coarse_grain.inlet import inlet_fields_from_snapshots
from pipeline.contracts.inlet_fields import read_inlet_fields, write_inlet_fields

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "cg"))
from test_harmonic_stage import A, snapshots, settings  # noqa: E402


class _St:
    period = 1.25

    class flow:
        dt = 1.25 / 24


def test_band_is_the_group_jackknife_of_the_replicate_runs(tmp_path, monkeypatch):
    f = inlet_fields_from_snapshots(settings(noise_groups=4), snapshots(A), t_ref=0.0)[0]
    path = tmp_path / "inlet_fields.h5"
    write_inlet_fields(path, f)
    h = read_inlet_fields(path).harmonic
    assert h.n_replicates == 4 and h.replicates_momentum_density.shape[:2] == (4, 2 * h.order + 1)
    t = np.arange(1, 73) * _St.flow.dt
    ck = {"meta": {"t": float(t[-1])}}

    def fake_run(st, inlet, outdir, progress=None, start=None):
        # an "FEM" whose traces follow the inlet's v_z at one point: differs between replicates as the inlet does;
        # it starts where the main run ended and settles after 2 more periods
        assert start is ck
        tr = t[-1] + np.arange(1, 49) * _St.flow.dt
        vz = np.array([inlet(np.array([[0.0, 0.0, 0.0]]), tt)[0, 2] for tt in tr])
        s = {k: vz * (1 + i) for i, k in enumerate(nb.BAND_SERIES)}
        s.update(times=tr, density_gap=vz, periodic_reached_at=float(tr[-1]))
        return {"_series": s}

    monkeypatch.setattr(nb, "run_settings", fake_run)
    monkeypatch.setattr(nb, "replace", lambda st, **kw: st)
    monkeypatch.setattr(nb, "read_checkpoint", lambda path: ck)
    band = nb.noise_band(_St, path, {"times": t}, "checkpoint.npz")
    assert band["replicates"] == 4 and len(band["times_s"]) == 24
    assert band["replicate_periods"] == [2.0] * 4 and all(band["replicate_periodic"])
    reps = np.asarray(band["density_A_replicates"])
    d = reps - reps.mean(axis=0)
    want = stats.t.ppf(0.975, 3) * np.sqrt(3 / 4 * np.sum(d * d, axis=0))
    np.testing.assert_allclose(band["density_A_half_width"], want)
    assert np.all(np.asarray(band["density_A_half_width"]) > 0)      # the replicates differ: the DEM noise
    assert np.all(np.asarray(band["density_A_half_width"]) < A)       # ... and it is small against the signal


def test_no_replicates_is_refused(tmp_path):
    f = inlet_fields_from_snapshots(settings(noise_groups=0), snapshots(A), t_ref=0.0)[0]
    write_inlet_fields(tmp_path / "i.h5", f)
    with pytest.raises(nb.FEMInputError, match="noise_groups"):
        nb.noise_band(_St, tmp_path / "i.h5", {"times": np.arange(24.0)}, tmp_path / "checkpoint.npz")


def test_a_replicate_off_the_main_runs_phases_is_refused(tmp_path, monkeypatch):
    f = inlet_fields_from_snapshots(settings(noise_groups=4), snapshots(A), t_ref=0.0)[0]
    write_inlet_fields(tmp_path / "i.h5", f)
    t = np.arange(1, 73) * _St.flow.dt
    half = t[-1] + (np.arange(1, 49) - 0.5) * _St.flow.dt        # half a step off the main run's phases
    monkeypatch.setattr(nb, "run_settings", lambda *a, **k: {"_series": {
        **{key: np.zeros(48) for key in nb.BAND_SERIES}, "times": half, "density_gap": np.zeros(48),
        "periodic_reached_at": None}})
    monkeypatch.setattr(nb, "replace", lambda st, **kw: st)
    monkeypatch.setattr(nb, "read_checkpoint", lambda path: {"meta": {"t": float(t[-1])}})
    with pytest.raises(RuntimeError, match="phases"):
        nb.noise_band(_St, tmp_path / "i.h5", {"times": t}, "checkpoint.npz")


def test_warm_start_record_is_the_last_period_with_its_start():
    # the periodic criterion compares a warm start's first period with the period before it, and its storage
    # needs the step at the start: n + 1 steps of the record, from every series, and no messages
    from fem.nip_run import _last_period
    n, T = 24, _St.period
    t = np.arange(1, 3 * n + 1) * T / n
    s = _last_period({"times": list(t), "density_gap": [[v, v] for v in t], "messages": ["x"]}, T)
    assert s["times"] == list(t[-n - 1:]) and [r[0] for r in s["density_gap"]] == list(t[-n - 1:])
    assert s["messages"] == []
