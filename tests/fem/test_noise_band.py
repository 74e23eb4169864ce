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

    def fake_run(st, inlet, outdir, progress=None):
        # an "FEM" whose traces follow the inlet's v_z at one point: differs between replicates as the inlet does
        vz = np.array([inlet(np.array([[0.0, 0.0, 0.0]]), tt)[0, 2] for tt in t])
        s = {k: vz * (1 + i) for i, k in enumerate(nb.BAND_SERIES)}
        s.update(times=t, density_gap=vz)
        return {"_series": s}

    monkeypatch.setattr(nb, "run_settings", fake_run)
    monkeypatch.setattr(nb, "replace", lambda st, **kw: st)
    band = nb.noise_band(_St, path, {"times": t})
    assert band["replicates"] == 4 and len(band["times_s"]) == 24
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
        nb.noise_band(_St, tmp_path / "i.h5", {"times": np.arange(24.0)})
