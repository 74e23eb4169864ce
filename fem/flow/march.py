"""Time march of the nip flow with recorded nip outputs (series over time, identical on every MPI rank)."""
from __future__ import annotations

import time

import numpy as np

__all__ = ["march", "RECORDED"]

_SERIES = ("pressure_upper", "pressure_lower", "density_gap", "pressure_A", "pressure_B", "density_A", "density_B",
           "nip_angle", "neutral_angle", "force_upper", "force_lower", "torque_upper", "torque_lower",
           "peak_pressure", "velocity_z_mid", "density_mid", "inlet_velocity_z", "slip_centre")
RECORDED = _SERIES + ("times", "mass_in", "mass_out", "mass_total", "newton_its", "cuts", "rho_min", "rho_max",
                      "clipped_low", "clipped_high", "clipped_mass", "moved_mass", "cpu_s")


def march(flow, probe, t_end: float, record_from: float = 0.0, callback=None, series: dict | None = None,
          period: float | None = None, on_period=None) -> dict:
    """Step ``flow`` to ``t_end``; record the probe outputs and the mass rates at every step with t ≥ record_from.

    ``series``: the record of an earlier part of the run (a checkpoint's), continued.  ``on_period(flow, rec)`` is
    called whenever t crosses a multiple of ``period`` (the record so far, lists); it returns True to stop the march
    there (the periodic state is reached).

    Returns a dict of arrays over the recorded times plus ``times``, ``mass_in``, ``mass_out``, ``mass_total``,
    ``newton_its``, ``cuts``, ``clipped_mass`` (∫(ρ − clip ρ) dx removed per step), ``moved_mass`` (mass above
    the ceiling moved to neighbouring nodes per step, ceiling.py), ``cpu_s`` (the CPU time of the march
    so far, this rank, cumulative over resumed runs), ``messages``, ``wall_time`` and ``cpu_time`` (this call) [s]."""
    rec = {k: [] for k in RECORDED}
    rec["messages"] = []
    if series:
        for k in rec:
            rec[k] = list(series.get(k, []))
    msgs = rec["messages"]
    t0, c0 = time.perf_counter(), time.process_time()
    if len(rec["cpu_s"]) < len(rec["times"]):      # a record from before cpu_s was kept: unknown there
        rec["cpu_s"] = [float("nan")] * (len(rec["times"]) - len(rec["cpu_s"])) + rec["cpu_s"]
    cpu0 = float(rec["cpu_s"][-1]) if rec["cpu_s"] and np.isfinite(rec["cpu_s"][-1]) else 0.0
    if not flow.started:
        flow.initialise(flow.t)
    eps = 1e-9 * max(1.0, abs(t_end))
    mark = (np.floor(flow.t / period + 1e-9) + 1) * period if period else np.inf
    while flow.t < t_end - eps:
        dt = min(flow.s.dt, t_end - flow.t)
        r = flow.step(dt)
        msgs += r.messages
        if flow.t >= record_from - 1e-12:
            o = probe.sample()
            d = flow.diagnostics()
            for k in _SERIES:
                rec[k].append(o[k])
            rec["times"].append(flow.t)
            for k in ("mass_in", "mass_out", "mass_total"):
                rec[k].append(d[k])
            rec["newton_its"].append(r.newton_its)
            rec["cuts"].append(r.cuts)
            rec["rho_min"].append(r.rho_min)
            rec["rho_max"].append(r.rho_max)
            rec["clipped_low"].append(r.clipped_low)
            rec["clipped_high"].append(r.clipped_high)
            rec["clipped_mass"].append(r.clipped_mass)
            rec["moved_mass"].append(r.moved_mass)
            rec["cpu_s"].append(cpu0 + time.process_time() - c0)    # this rank's CPU, cumulative over resumes
            for k, v in o.items():
                if not np.all(np.isfinite(v)):
                    from .solver import FlowSolverError
                    raise FlowSolverError(f"output {k} became non-finite at t = {flow.t:.6g} s")
        if callback is not None:
            callback(flow)
        if period and flow.t >= mark - 1e-9 * period:
            mark += period
            if on_period is not None and on_period(flow, rec):
                break
    out = {k: np.asarray(v, float) for k, v in rec.items() if k != "messages"}
    out["messages"] = list(msgs)
    out["wall_time"] = time.perf_counter() - t0
    out["cpu_time"] = time.process_time() - c0
    return out
