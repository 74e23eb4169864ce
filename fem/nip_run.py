"""One FEM run of a :class:`fem.scene_settings.FEMSettings` record: mesh, flow, march to t_end (or on to the periodic
state, up to t_max), checkpoint every screw period, outputs (nip.h5, field files, metrics.json on rank 0).
"""
from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx: the dolfinx wheel's HDF5 breaks a later h5py import
import numpy as np

from fem.dpc import load_table
from fem.feeds import feed_inlet
from fem.flow import NipFlow
from fem.flow import checkpoint as ckpt
from fem.flow.field_files import FieldFiles
from fem.flow.inlet import check_feed
from fem.flow.march import march, period_checks, settled_run
from fem.flow.outputs import NipProbe
from fem.metrics import FeedZoneMonitor, feed_needs, inlet_plane_record, nip_metrics, plug_checks
from fem.scene_settings import FEMSettings
from meshes.nip_mesh import build_nip_mesh
from pipeline.atomic import write_json
from pipeline.contracts.nip import NipData, write_nip
from pipeline.progress import StageProgress

__all__ = ["run_settings", "fingerprint"]


def fingerprint(st: FEMSettings, inlet_id: str) -> str:
    """SHA-256 of everything that changes the solution up to a time t (the settings but the end times and the output
    cadence, and the inlet's identity): a checkpoint with this fingerprint continues this run."""
    import hashlib
    d = asdict(replace(st, t_end=1.0, t_max=None, fields_every=0, notes=()))
    text = json.dumps({"settings": d, "inlet": inlet_id}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def run_settings(st: FEMSettings, inlet, outdir=None, scene_text: str = "", comm=None,
                 extra_metrics: dict | None = None, inlet_id: str = "", progress=None,
                 start: dict | None = None) -> dict:
    """Build the mesh, march to t_end (or on to the periodic state, up to t_max), write outputs to ``outdir`` (if
    given) and return the metrics.

    ``start``: a checkpoint of this mesh (:func:`fem.flow.checkpoint.read_checkpoint`) to start from instead of the
    cold start: its state, and its last screw period of record as the period before the first (the periodic
    criterion compares the first period with it), so the record holds one period before the start.

    With ``outdir`` and an ``inlet_id`` (a string naming the inlet: a hash of the inlet file, or the uniform speed),
    the state is checkpointed to ``outdir/checkpoint.npz`` at every screw period, and a run whose checkpoint fits
    (same fingerprint, not past the end) resumes from it: raising ``t_end``/``t_max`` continues a finished run."""
    import time
    wall0 = time.perf_counter()    # the stage's wall time: mesh, forms, march and outputs (the march alone is below)

    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    comm = comm or MPI.COMM_WORLD
    inlet, transport = feed_inlet(st, inlet)
    mesh, ft = build_nip_mesh(st.geometry, st.mesh, comm)
    flow = NipFlow(mesh, ft, st.geometry, st.flow, load_table(st.alpha), inlet)
    feed = check_feed(flow, np.linspace(0.0, st.period, 8, endpoint=False))
    probe = NipProbe(flow, nx=st.n_x_out, na=st.n_angle_out, ab_offset=st.trace_offset)
    writers = _open_writers(flow, outdir) if outdir is not None else None
    k = [0]
    feed_zone = FeedZoneMonitor(flow)

    def cb(fl):
        k[0] += 1
        feed_zone.sample()
        if writers and st.fields_every and k[0] % st.fields_every == 0:
            for w in writers:
                w.write(fl.t)

    ck_path = Path(outdir) / "checkpoint.npz" if (outdir is not None and inlet_id) else None
    fp = fingerprint(st, inlet_id) if ck_path is not None else ""
    t_stop = st.t_max if st.t_max is not None else st.t_end
    series, resumed, notes = None, None, []
    if ck_path is not None and ck_path.exists():
        ck = ckpt.read_checkpoint(ck_path)
        t_ck = float(ck["meta"]["t"])
        if not ckpt.matches(ck, fp):
            notes.append(f"checkpoint {ck_path.name} is of another problem (settings or inlet differ): not used, "
                         f"overwritten")
        elif t_ck > t_stop * (1 + 1e-9):
            notes.append(f"checkpoint {ck_path.name} is at t = {t_ck:.6g} s, past this run's end {t_stop:.6g} s: "
                         f"not used, overwritten")
        else:
            ckpt.restore(flow, ck)
            series, resumed = ck["series"], t_ck
            k[0] = len(series.get("times", []))
    elif start is not None:
        ckpt.restore(flow, start)
        series = _last_period(start["series"], st.period)
        k[0] = len(series["times"])
    state = {"periodic": None}

    def periodic(rec, t) -> bool:
        """The march-on criterion: past t_end, the last PERIODIC_RUN complete periods each stored less than
        periodic_tolerance of their inflow and changed the ribbon map by less than periodic_map_tolerance."""
        b = period_checks(rec, st)
        last = b[-1] if b else None
        return st.t_max is not None and t >= st.t_end * (1 - 1e-9) and settled_run(b, st), last

    if resumed is not None and periodic(series, resumed)[0]:      # a finished march to the periodic state: done
        t_stop, state["periodic"] = resumed, resumed
    bar = _Progress(st, t_stop, flow.t, progress if flow.comm.rank == 0 else "off")   # one display, not one per rank

    def on_period(fl, rec):
        if ck_path is not None:
            ckpt.write_checkpoint(ck_path, fl, rec, {"fingerprint": fp, "steps": k[0]})
        ok, last = periodic(rec, fl.t)
        bar.end_of_period(fl.t, last)
        if ok:
            state["periodic"] = float(fl.t)
        return ok

    try:
        res = march(flow, probe, t_stop, st.record_from, callback=cb, series=series, period=st.period,
                    on_period=on_period)
        bar.close(done=True)
    finally:
        bar.close()
    if ck_path is not None and (resumed is None or flow.t > resumed):   # the end state too: a later run continues it
        ckpt.write_checkpoint(ck_path, flow, res, {"fingerprint": fp, "steps": k[0]})
    if resumed is not None:
        res["messages"].insert(0, f"resumed from the checkpoint at t = {resumed:.6g} s")
    res["messages"] = notes + res["messages"]
    res["periodic_reached_at"] = state["periodic"]
    if writers:
        for w in writers:
            w.write(flow.t)
            w.close()
    metrics = nip_metrics(st, flow, res, feed)
    if not feed_zone.stress:      # a resumed run that was finished: the checkpoint's state stands for the period
        feed_zone.sample()
    metrics["inlet_plane"] = inlet_plane_record(st, transport)
    metrics["feed_needs"] = feed_needs(st, feed)
    metrics.update(plug_checks(st, flow, res, feed_zone, metrics))
    metrics["resumed_from_t_s"] = resumed
    metrics["checkpoint"] = ck_path.name if ck_path is not None else None
    metrics.update(extra_metrics or {})
    metrics["wall_time_s"] = time.perf_counter() - wall0
    if outdir is not None:
        _write_outputs(st, probe, res, metrics, Path(outdir), scene_text, comm)
    res["probe_x"] = probe.x
    res["roll_angle"] = probe.roll_angle
    metrics["_series"] = res
    return metrics


def _last_period(series: dict, period: float) -> dict:
    """The record of the last screw period (T_S − t, T_S], with the step at its start (the period's storage)."""
    t = np.asarray(series["times"], float)
    keep = t >= t[-1] - period * (1 + 1e-9)
    return {k: [v for v, s in zip(vals, keep) if s] for k, vals in series.items() if k != "messages"} | {
        "messages": []}


class _Progress:
    """Progress of the FEM march on the stages' one display (``pipeline.progress.StageProgress``): a bar over
    simulated time on a terminal, a line per screw period with ``ROLLCOMP_PROGRESS=log`` (the Snakemake rules)."""

    def __init__(self, st, t_end, t0, flag=None):
        self.period = st.period
        self.display = StageProgress(t_end, t0=t0, stage="FEM", flag=flag, every=0.0)

    def end_of_period(self, t, last):
        stored = "first period" if last is None or last["storage_over_inflow"] is None else \
            f"stored {last['storage_over_inflow']:+.1%} of the inflow, clipped {last['clipped_over_inflow']:.1%}" + (
                f", moved by the ceiling {last['moved_over_inflow']:.1%}" if last.get("moved_over_inflow") else "") + (
                f", ribbon map changed {last['ribbon_map_change']:.2%}" if last.get("ribbon_map_change") is not None
                else "")
        self.display.update(t, f"period {t / self.period:.0f}", stored)

    def close(self, done=False):
        self.display.close(done=done)


def _write_outputs(st, probe, res, metrics, outdir, scene_text, comm):
    if comm.rank != 0:
        return
    outdir.mkdir(parents=True, exist_ok=True)
    extra = {"nip_angle": res["nip_angle"], "neutral_angle": res["neutral_angle"],
             "force_upper": res["force_upper"], "force_lower": res["force_lower"],
             "torque_upper": res["torque_upper"], "torque_lower": res["torque_lower"],
             "mass_in": res["mass_in"], "mass_out": res["mass_out"], "velocity_z_mid": res["velocity_z_mid"],
             "density_mid": res["density_mid"], "inlet_velocity_z": res["inlet_velocity_z"],
             "inlet_y": np.tile(probe.y_inlet, (len(res["times"]), 1))}
    units = {"nip_angle": "rad", "neutral_angle": "rad", "force_upper": "N", "force_lower": "N",
             "torque_upper": "N m", "torque_lower": "N m", "mass_in": "m^3/s (relative density x volume rate)",
             "mass_out": "m^3/s (relative density x volume rate)",
             "velocity_z_mid": "m/s (t, roll angle, x) on y = 0", "density_mid": "- (t, roll angle, x) on y = 0",
             "inlet_velocity_z": "m/s (t, y, x) on the inlet plane", "inlet_y": "m (inlet sample y, repeated per t)"}
    data = NipData(x=probe.x, roll_angle=probe.roll_angle, times=res["times"], pressure_upper=res["pressure_upper"],
                   pressure_lower=res["pressure_lower"], density_gap=res["density_gap"], x_A=probe.x_A,
                   x_B=probe.x_B, pressure_A=res["pressure_A"], pressure_B=res["pressure_B"],
                   density_A=res["density_A"], density_B=res["density_B"], extra=extra)
    write_nip(outdir / "nip.h5", data, scene_text=scene_text, units=units)
    write_json(outdir / "metrics.json", metrics)


def _open_writers(flow, outdir):
    """The field files: velocity.bp (VTX), density and pressure in fields.xdmf."""
    return [FieldFiles(flow, outdir)]
