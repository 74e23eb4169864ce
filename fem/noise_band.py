"""The 95 % band of a FEM run's traces from the DEM sampling noise: the FEM rerun on each delete-a-group jackknife
replicate g = 1 … G of the harmonic inlet fit, SE² = (G − 1)/G Σ_g (θ_g − θ̄)², half-width t_{G−1, 0.975} SE.
Each rerun starts from the main run's final state and marches to its own periodic state (the periodic state does
not depend on the start: verify case ``periodic_state_start_independent``).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from fem.feeds import cg_inlet
from fem.flow.checkpoint import read_checkpoint
from fem.nip_run import run_settings
from fem.scene_settings import FEMInputError, FEMSettings
from pipeline.contracts.inlet_fields import read_inlet_fields

__all__ = ["noise_band", "BAND_SERIES"]


#: traces of the FEM run that get a noise band
BAND_SERIES = ("density_A", "density_B", "pressure_A", "pressure_B", "peak_pressure")


def noise_band(st: FEMSettings, inlet, series: dict, start) -> dict:
    """The 95 % band of the last period's A/B traces, mean ρ_gap and peak pressure from the DEM sampling noise:
    the FEM rerun on each delete-a-group jackknife replicate g = 1 … G of the harmonic inlet fit
    (coarse_grain/harmonic.py ``group_replicates``), SE² = (G − 1)/G Σ_g (θ_g − θ̄)², half-width t_{G−1, 0.975} SE.
    ``start``: the main run's final checkpoint (fem/flow/checkpoint.py); each replicate starts from it and marches
    on until the periodic criterion (fem/flow/march.py ``settled_run``) holds again, at most as long as the main run
    marched; the band is over each replicate's last period, at the main run's phases."""
    import time

    from scipy import stats

    h = read_inlet_fields(inlet).harmonic
    G = 0 if h is None else h.n_replicates
    if G < 2:
        raise FEMInputError("fem.noise_band: inlet_fields.h5 holds no jackknife replicates (rerun `rollcomp cg` "
                            "with cg.phase_method: harmonic and cg.noise_groups >= 2)")
    c0, w0 = time.process_time(), time.perf_counter()
    t = np.asarray(series["times"])
    n_last = max(1, int(round(st.period / st.flow.dt)))
    last = slice(max(0, len(t) - n_last), None)
    reps = {k: [] for k in BAND_SERIES}
    gap = []
    ck = read_checkpoint(start)
    t0 = float(ck["meta"]["t"])
    if abs(t0 - float(t[-1])) > 1e-9 * st.period:
        raise RuntimeError(f"noise band: the checkpoint {start} is at t = {t0:.6g} s, the main run ended at "
                           f"{float(t[-1]):.6g} s")
    on = replace(st, t_end=t0, t_max=2.0 * t0)        # from the main run's end, as long again at most
    periods, settled = [], []
    for g in range(G):
        f, _ = cg_inlet(inlet, replicate=g)
        r = run_settings(on, f, None, progress="off", start=ck)["_series"]
        shift = (np.asarray(r["times"], float)[-n_last:] - t[last]) / st.period   # whole periods
        if len(shift) != n_last or np.max(np.abs(shift - np.round(shift))) > 1e-6:
            raise RuntimeError(f"noise band: replicate {g}'s last period is not at the main run's phases")
        for k in BAND_SERIES:
            reps[k].append(np.asarray(r[k], float)[-n_last:])
        gap.append(float(np.mean(np.asarray(r["density_gap"], float)[-n_last:])))
        periods.append(round((float(r["times"][-1]) - t0) / st.period, 6))
        settled.append(r["periodic_reached_at"] is not None)
    q = float(stats.t.ppf(0.975, G - 1))

    def half_width(a):
        a = np.asarray(a, float)
        d = a - a.mean(axis=0)
        return q * np.sqrt((G - 1) / G * np.sum(d * d, axis=0))

    out = {"method": "delete-a-group jackknife over the CG window, the FEM run on each replicate from the main "
                     "run's final state to its periodic state", "replicates": G, "level": 0.95,
           "times_s": t[last].tolist(), "replicate_periods": periods, "replicate_periodic": settled}
    for k in BAND_SERIES:
        out[f"{k}_half_width"] = half_width(reps[k]).tolist()
        out[f"{k}_replicates"] = np.asarray(reps[k]).tolist()
    out["mean_density_gap_half_width"] = float(half_width(np.asarray(gap)))
    out["peak_pressure_max_half_width_Pa"] = float(half_width([np.max(a) for a in reps["peak_pressure"]]))
    out["cpu_time_s"] = time.process_time() - c0
    out["wall_time_s"] = time.perf_counter() - w0
    return out
