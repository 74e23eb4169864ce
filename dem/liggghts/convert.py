"""LIGGGHTS dumps -> the ``particles.h5`` and ``throughput.h5`` contracts (SI units).

Throughput across a plane z = z_k (normal +z, the flow direction) between consecutive dumps a -> b:

    V̇_k = Σ_i V_i [H(z_i^b - z_k) - H(z_i^a - z_k)] / (t_b - t_a),   V_i = 4/3 π r_i³,

over the particles present (same id) in both dumps; with a periodic axis of length L along z the Heaviside
difference becomes the number of periodic images of the plane crossed, floor((z^a + Δz - z_k)/L) - floor((z^a - z_k)/L)
with Δz the minimum-image displacement. Particles inserted or removed between the dumps are not counted (they did
not cross observably); the interval is assumed short enough that no particle crosses a plane and returns.
The rate is attributed to the end of the interval, t_b, as the throughput contract defines.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pipeline.contracts.liggghts_dump import ContractError, DumpFrame, iter_dumps
from pipeline.contracts.particles import ParticlesWriter
from pipeline.contracts.throughput import write_throughput

__all__ = ["REQUIRED_COLUMNS", "frame_arrays", "plane_crossings", "throughput_from_frames", "convert_dumps"]

REQUIRED_COLUMNS = ("id", "radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")


def frame_arrays(frame: DumpFrame) -> dict:
    """ids, position, velocity, omega, radius, mass of one dump frame (the particles.h5 snapshot fields)."""
    cols = frame.columns
    missing = [c for c in REQUIRED_COLUMNS if c not in cols]
    if missing:
        raise ContractError(f"LIGGGHTS dump at timestep {frame.timestep} lacks columns {missing}; the deck must "
                            f"'dump custom' {' '.join(REQUIRED_COLUMNS)}")
    return {"ids": cols["id"].astype(np.int64),
            "position": np.stack([cols["x"], cols["y"], cols["z"]], axis=1),
            "velocity": np.stack([cols["vx"], cols["vy"], cols["vz"]], axis=1),
            "omega": np.stack([cols["omegax"], cols["omegay"], cols["omegaz"]], axis=1),
            "radius": cols["radius"].copy(), "mass": cols["mass"].copy()}


def plane_crossings(ids_a, z_a, ids_b, z_b, radius_b, plane_z, period_z: float | None = None):
    """Signed particle volume (m³) crossing each plane in +z between two frames; shape (n_planes,)."""
    plane_z = np.atleast_1d(np.asarray(plane_z, float))
    common, ia, ib = np.intersect1d(np.asarray(ids_a), np.asarray(ids_b), assume_unique=True, return_indices=True)
    za, zb = np.asarray(z_a, float)[ia], np.asarray(z_b, float)[ib]
    vol = 4.0 / 3.0 * math.pi * np.asarray(radius_b, float)[ib] ** 3
    if period_z is None:
        crossed = (zb[:, None] >= plane_z[None, :]).astype(np.int64) - (za[:, None] >= plane_z[None, :])
    else:
        L = float(period_z)
        if not L > 0:
            raise ValueError(f"period_z = {period_z}: must be > 0 (m)")
        dz = zb - za
        dz -= L * np.round(dz / L)  # minimum image
        za_ = za[:, None] - plane_z[None, :]
        crossed = np.floor((za_ + dz[:, None]) / L) - np.floor(za_ / L)
    return vol @ crossed


def throughput_from_frames(frames, plane_z, dt: float, period_z: float | None = None):
    """(times (n-1,), volume_rate (n-1, n_planes), particle_count (n-1,), kinetic_energy (n-1,)) from an iterable
    of n frames in time order (consumed one at a time).

    dt is the LIGGGHTS time step (s): t = timestep · dt. Kinetic energy (J) = Σ ½ m v² + ½ (2/5 m r²) ω² at t_b.
    """
    if not dt > 0:
        raise ValueError(f"dt = {dt}: the LIGGGHTS time step must be > 0 (s)")
    it = iter(frames)
    first = next(it, None)
    if first is None:
        raise ContractError("throughput needs at least two dumps, got none")
    times, rates, count, ke = [], [], [], []
    prev = frame_arrays(first)
    t_prev = first.timestep * dt
    for fr in it:
        cur = frame_arrays(fr)
        t = fr.timestep * dt
        if t <= t_prev:
            raise ContractError(f"dump timesteps must increase, found {fr.timestep} after {round(t_prev / dt)}")
        vol = plane_crossings(prev["ids"], prev["position"][:, 2], cur["ids"], cur["position"][:, 2],
                              cur["radius"], plane_z, period_z)
        times.append(t)
        rates.append(vol / (t - t_prev))
        count.append(len(cur["ids"]))
        m, r = cur["mass"], cur["radius"]
        ke.append(0.5 * np.sum(m * np.sum(cur["velocity"] ** 2, 1)) +
                  0.5 * np.sum(0.4 * m * r ** 2 * np.sum(cur["omega"] ** 2, 1)))
        prev, t_prev = cur, t
    if not times:
        raise ContractError("throughput needs at least two dumps, got one")
    return np.array(times), np.array(rates).reshape(len(times), -1), np.array(count, float), np.array(ke)


def convert_dumps(dump_pattern, particles_path, *, dt: float, plane_z=None, throughput_path=None,
                  period_z: float | None = None, plane_band: float | None = None, scene_text: str = "",
                  full_every: int = 1):
    """Convert LIGGGHTS ``dump custom`` files (glob ``dump_pattern``) into ``particles.h5`` [and ``throughput.h5``].

    Every ``full_every``-th frame goes to group "full"; with ``plane_band`` (m) every frame's particles within
    ``plane_band`` of any plane z_k go to group "plane". Returns the number of frames read.
    """
    if full_every < 1:
        raise ValueError(f"full_every = {full_every}: must be >= 1")
    if plane_band is not None and plane_z is None:
        raise ValueError("plane_band needs plane_z")
    attrs = {"engine": "LIGGGHTS", "source": str(dump_pattern), "dt": float(dt)}
    n = 0
    with ParticlesWriter(particles_path, scene_text=scene_text, attrs=attrs) as w:
        for k, fr in enumerate(iter_dumps(dump_pattern)):
            n += 1
            a = frame_arrays(fr)
            t = fr.timestep * dt
            if k % full_every == 0:
                w.add_snapshot(t, **a, group="full")
            if plane_band is not None:
                z = a["position"][:, 2]
                near = np.any(np.abs(z[:, None] - np.asarray(plane_z, float)[None, :]) <= plane_band, axis=1)
                w.add_snapshot(t, **{key: v[near] for key, v in a.items()}, group="plane")
    if throughput_path is not None:
        if plane_z is None:
            raise ValueError("throughput_path needs plane_z")
        times, rate, count, ke = throughput_from_frames(iter_dumps(dump_pattern), plane_z, dt, period_z)
        write_throughput(Path(throughput_path), plane_z=np.asarray(plane_z, float), times=times, volume_rate=rate,
                         scene_text=scene_text, extra={"particle_count": count, "kinetic_energy": ke},
                         attrs={"engine": "LIGGGHTS"})
    return n
