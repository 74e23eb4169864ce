"""Checkpoint/restart of the nip flow: the state (t, velocity u, relative density ρ) and the series recorded so far,
in one ``.npz`` written atomically (temporary file, then ``os.replace``; no pickle: ``allow_pickle=False``).

The state is the whole state of the staggered scheme: a step needs u and ρ (the DPC coefficients are functions of ρ,
the lagged friction pressure is taken from u, the inlet is set from t) and the BDF2 history (ρ_{n−1}, u_{n−1}, the
previous step h_prev and the BDF2 term of the mass record, fem/flow/time_scheme.py), so a resumed run repeats the
uninterrupted one; a checkpoint without the history (``h_prev`` null) resumes with one backward-Euler step.  Dof
values are stored with their coordinates, not their numbers, so a run can resume on another number of MPI ranks:
each rank finds its dofs among the stored points (they must coincide to 1e-9 of the domain size).  A fingerprint of
everything that changes the solution except the end time guards against resuming another problem: such a checkpoint
is set aside with a message (:func:`matches`); one that cannot be read is an error.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pipeline.atomic import atomic_path

from .march import RECORDED

__all__ = ["FORMAT", "FEMCheckpointError", "write_checkpoint", "read_checkpoint", "restore", "matches"]

FORMAT = "rollcomp.fem.checkpoint/1"


class FEMCheckpointError(ValueError):
    """A FEM checkpoint file is malformed or does not fit the mesh."""


def _gather(func):
    """(coordinates (n, 3), values (n, bs)) of the owned dofs of every rank, on every rank."""
    V = func.function_space
    im, bs = V.dofmap.index_map, V.dofmap.index_map_bs
    n = im.size_local
    xyz = V.tabulate_dof_coordinates()[:n]
    val = func.x.array[: n * bs].reshape(n, bs)
    comm = V.mesh.comm
    xs, vs = comm.allgather(xyz), comm.allgather(val)
    return np.concatenate(xs), np.concatenate(vs)


def write_checkpoint(path, flow, series: dict, meta: dict) -> None:
    """Write the flow state and the recorded ``series`` (the march record: the ``fem.flow.march.RECORDED`` keys,
    lists or arrays of equal length, and ``messages``) to ``path`` (collective: every rank calls it, rank 0
    writes)."""
    ux, uv = _gather(flow.u)
    rx, rv = _gather(flow.rho)
    _, upv = _gather(flow.u_nm1)
    _, rpv = _gather(flow.rho_nm1)
    if flow.comm.rank != 0:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {"u_xyz": ux, "u": uv, "rho_xyz": rx, "rho": rv, "u_prev": upv, "rho_prev": rpv}
    keys = [k for k in RECORDED if k in series]
    for k in keys:
        data["series_" + k] = np.asarray(series[k], float)
    m = dict(meta, format=FORMAT, t=float(flow.t), series_keys=keys, messages=list(series.get("messages", [])),
             h_prev=flow.h_prev, mass_history=float(flow.mass_history))
    data["meta"] = np.array(json.dumps(m, default=float))
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **data)


def read_checkpoint(path) -> dict:
    """The checkpoint at ``path`` as {"meta": dict, "u_xyz", "u", "rho_xyz", "rho": arrays, "series": dict of lists}.
    Raises :class:`FEMCheckpointError` naming the path and what is wrong."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            fmt = meta.get("format") if isinstance(meta, dict) else None
            if fmt != FORMAT:
                raise FEMCheckpointError(f"checkpoint {path}: format {fmt!r}, expected {FORMAT!r}")
            out = {k: np.array(z[k], float) for k in ("u_xyz", "u", "rho_xyz", "rho")}
            for k in ("u_prev", "rho_prev"):            # the BDF2 history (absent: resume with an Euler step)
                if k in z.files:
                    out[k] = np.array(z[k], float)
            out["series"] = {k: list(np.array(z["series_" + k], float)) for k in meta["series_keys"]}
    except FEMCheckpointError:
        raise
    except (OSError, KeyError, ValueError, TypeError, EOFError) as exc:
        raise FEMCheckpointError(f"checkpoint {path}: cannot be read ({type(exc).__name__}: {exc})") from None
    n = {len(v) for v in out["series"].values()}
    if len(n) > 1:
        raise FEMCheckpointError(f"checkpoint {path}: the recorded series have different lengths {sorted(n)}")
    for a, b in (("u_xyz", "u"), ("rho_xyz", "rho"), ("u_xyz", "u_prev"), ("rho_xyz", "rho_prev")):
        if b not in out:
            continue
        if out[a].ndim != 2 or out[a].shape[1] != 3 or len(out[a]) != len(out[b]) or not np.all(np.isfinite(out[b])):
            raise FEMCheckpointError(f"checkpoint {path}: {b} has shape {out[b].shape} against {out[a].shape} "
                                     f"coordinates, or non-finite values")
    out["series"]["messages"] = list(meta.get("messages", []))
    out["meta"] = meta
    return out


def matches(ck: dict, fingerprint: str) -> bool:
    """Whether the checkpoint was written for the problem with this fingerprint."""
    return ck["meta"].get("fingerprint") == fingerprint


def _place(func, xyz, values, what: str, target=None):
    from scipy.spatial import cKDTree
    V = func.function_space
    bs = V.dofmap.index_map_bs
    mine = V.tabulate_dof_coordinates()
    span = float(np.max(np.ptp(xyz, axis=0))) if len(xyz) else 1.0
    d, i = cKDTree(xyz).query(mine)
    bad = int(np.sum(d > 1e-9 * span))
    bad = V.mesh.comm.allreduce(bad)
    if bad or values.shape[1] != bs:
        raise FEMCheckpointError(f"checkpoint: {bad} {what} dofs of this mesh are not among the stored points "
                                 f"(or {values.shape[1]} components stored against {bs}): another mesh")
    (func if target is None else target).x.array[:] = values[i].reshape(-1)


def restore(flow, ck: dict) -> None:
    """Put the checkpoint's state into ``flow`` (time, u, ρ, DPC coefficients, the regularisation at its target,
    the BDF2 history where stored); the next ``flow.step`` continues the checkpointed run."""
    _place(flow.u, ck["u_xyz"], ck["u"], "velocity")
    _place(flow.rho, ck["rho_xyz"], ck["rho"], "density")
    flow.t = float(ck["meta"]["t"])
    flow.resume_state()
    h_prev = ck["meta"].get("h_prev")
    if h_prev is not None and "u_prev" in ck and "rho_prev" in ck:
        _place(flow.u, ck["u_xyz"], ck["u_prev"], "velocity", target=flow.u_nm1)
        _place(flow.rho, ck["rho_xyz"], ck["rho_prev"], "density", target=flow.rho_nm1)
        flow.set_history(None, None, h_prev, ck["meta"].get("mass_history", 0.0))
    else:
        flow.set_history(None, None, None, ck["meta"].get("mass_history", 0.0))
