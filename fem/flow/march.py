"""Time march of the nip flow with recorded nip outputs (series over time, identical on every MPI rank), and the
periodic-state criterion that stops it.

Mass budget of screw period k, (kT_S, (k+1)T_S]: inflow ∫ṁ_in dt, outflow ∫ṁ_out dt (rectangle rule on the recorded
steps), storage ΔM = ∫ρ dx at its end − at its start, clipped mass Σ of the density clip, each over the inflow.
Periodic state: in each of the last PERIODIC_RUN periods |storage| < periodic_tolerance and the ribbon map
(density over x and phase) changed by less than periodic_map_tolerance (relative L2) from the period before.
"""
from __future__ import annotations

import time

import numpy as np

from .solver import FlowSolverError

__all__ = ["march", "RECORDED", "PERIODIC_RUN", "PERIODIC_MIN_PERIODS", "settled_run", "map_changes",
           "period_checks", "period_budget"]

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


PERIODIC_RUN = 2         # consecutive periods that must meet the periodic criterion
PERIODIC_MIN_PERIODS = PERIODIC_RUN + 1   # the first period has no recorded start, so no budget


def settled(last: dict | None, tol: float) -> bool:
    """One period's storage test: its stored mass changed by less than tol × its inflow."""
    return last is not None and last["storage_over_inflow"] is not None and abs(last["storage_over_inflow"]) < tol


def settled_run(budget: list[dict], st) -> bool:
    """The periodic-state criterion: each of the last PERIODIC_RUN periods passes the storage test and changed the
    ribbon map by less than ``st.periodic_map_tolerance`` from the period before (one lucky period does not stop a
    march)."""
    run = budget[-PERIODIC_RUN:]
    return len(run) == PERIODIC_RUN and all(
        settled(b, st.periodic_tolerance) and b.get("ribbon_map_change") is not None
        and b["ribbon_map_change"] < st.periodic_map_tolerance for b in run)


def map_changes(times, maps, period: float) -> dict[int, float]:
    """Relative L2 change ‖D_k − D_{k−1}‖ / ‖D_k‖ of a map D (steps × x) over the steps of period k against those
    of period k − 1, for each complete period k whose predecessor has as many steps (period numbers from 1)."""
    t = np.asarray(times, float)
    D = np.asarray(maps, float)
    if len(t) < 2:
        return {}
    out, prev = {}, None
    for k in range(int(np.floor(t[-1] / period + 1e-9))):
        a, b = k * period, (k + 1) * period
        sel = (t > a + 1e-9 * period) & (t <= b + 1e-9 * period)
        cur = D[sel]
        if prev is not None and len(prev) == len(cur) and len(cur):
            norm = float(np.linalg.norm(cur))
            out[k + 1] = float(np.linalg.norm(cur - prev) / norm) if norm > 0 else float("inf")
        prev = cur
    return out


def period_checks(rec, st) -> list[dict]:
    """The mass budget of every complete period (:func:`period_budget`) with its ribbon-map change."""
    b = period_budget(rec["times"], rec["mass_in"], rec["mass_out"], rec["mass_total"], rec["clipped_mass"],
                      st.period, rec.get("moved_mass"))
    ch = map_changes(rec["times"], rec["density_gap"], st.period) if len(rec.get("density_gap", [])) else {}
    for p in b:
        p["ribbon_map_change"] = ch.get(p["period"])
    return b


def period_budget(times, mass_in, mass_out, mass_total, clipped, period: float, moved=None) -> list[dict]:
    """Mass budget of every complete screw period k (kT, (k+1)T] covered by the record (rates in relative
    density × m³/s): inflow ∫ṁ_in dt and outflow ∫ṁ_out dt by the rectangle rule on the recorded steps,
    storage = ∫ρ dx at the period's end − at its start (None for a period whose start is not recorded), clipped
    mass Σ of the density clip; each divided by the inflow.  With ``moved`` (per step, as long as ``times``) also
    the mass the conserving ceiling moved (kept, so not a term of the budget) over the inflow."""
    t = np.asarray(times, float)
    if len(t) < 2:
        return []
    q_in, q_out, M, clip = (np.asarray(a, float) for a in (mass_in, mass_out, mass_total, clipped))
    mv = np.asarray(moved, float) if moved is not None and len(moved) == len(t) else None
    dt = np.diff(np.r_[t[0] - (t[1] - t[0]), t])
    out = []
    for k in range(int(np.floor(t[-1] / period + 1e-9))):
        a, b = k * period, (k + 1) * period
        sel = np.where((t > a + 1e-9 * period) & (t <= b + 1e-9 * period))[0]
        if len(sel) < 2:
            continue
        before = np.where(t <= a + 1e-9 * period)[0]
        inflow = float(np.sum(q_in[sel] * dt[sel]))
        if inflow <= 0:
            continue
        storage = float(M[sel[-1]] - M[before[-1]]) if len(before) else None
        out.append({"period": k + 1, "t_start_s": a, "t_end_s": b,
                    "outflow_over_inflow": float(np.sum(q_out[sel] * dt[sel])) / inflow,
                    "storage_over_inflow": storage / inflow if storage is not None else None,
                    "clipped_over_inflow": float(np.sum(clip[sel])) / inflow})
        if mv is not None:
            out[-1]["moved_over_inflow"] = float(np.sum(mv[sel])) / inflow
    return out
