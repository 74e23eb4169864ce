"""Stage entry of the coarse graining: DEM outputs → ``inlet_fields.h5``, ``profiles.h5`` (thesis 3.3, 3.4).

``run(scene, outdir, dem_dir)`` reads ``<dem_dir>/particles.h5`` (series ``plane`` at every output step,
``full`` at a coarse interval) and ``<dem_dir>/throughput.h5``, and writes

- ``inlet_fields.h5``: the phase-averaged fields (eq. 3.11) on the CG grid at the inlet plane;
- ``profiles.h5``: Σ(V̇(z;t)) (eq. 3.9), cylindrical components along z (eq. 3.12), v(t) on the planes z0, z1, z2
  with their FFT period and v_x–v_y phase difference, one CG snapshot with its particle slice (fig. 3.7), and the
  flux consistency ∫∫ p̄_z dA against ρ_P V̇ at the CG plane.

The numerical work takes a ``CGSettings`` record; ``settings_from_scene`` is the only code that knows the scene
schema. Data window: the gathering phase of ``throughput.h5`` (phase label 3) when labelled, else the last
N screw periods of the plane series.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from pipeline.contracts.inlet_fields import write_inlet_fields
from pipeline.contracts.particles import read_particles
from pipeline.contracts.throughput import read_throughput
from pipeline.scene import resolved_yaml

from .diagnostics import cylindrical_profiles, dominant_period, plane_time_series, rotation_sign, throughput_deviation
from .inlet import inlet_fields_from_snapshots
from .inputs import liggghts_series
from .profiles import write_profiles
from .settings import CGSettings, SettingsError, settings_from_scene
from .signal_metrics import inlet_harmonic_metrics, plane_signal_metrics
from .sources import FramesSource, H5Source, crossing_throughput

__all__ = ["run", "run_files", "run_dumps"]


def _window(settings, plane_times, thr):
    """(t_ref, t_end) of the phase average: ``t_start`` if set, else the gathering phase of throughput.h5 if
    labelled, else the last N periods of the record."""
    T, N = settings.period, settings.n_periods
    dt = float(np.median(np.diff(plane_times))) if plane_times.size > 1 else 0.0
    if settings.t_start is not None:
        start = float(settings.t_start)
    elif thr is not None and "phase" in thr and np.any(thr["phase"] == 3):
        tg = thr["times"][thr["phase"] == 3]
        dtt = float(np.median(np.diff(thr["times"]))) if thr["times"].size > 1 else 0.0
        start = tg[0] - dtt * (1 + 1e-6)  # the interval ending at tg[0] starts one output step earlier
    else:
        start = plane_times[-1] + dt - N * T
    cand = plane_times[plane_times >= start - 1e-9 * T]
    if cand.size == 0:
        raise SettingsError(f"no plane snapshot after t = {start:.6g} s for the phase average")
    t_ref = float(cand[0])
    return t_ref, t_ref + N * T


def run_files(settings: CGSettings, outdir, particles_path, throughput_path=None, scene_text: str = "") -> dict:
    """The stage on explicit files (``run`` resolves them from the scene); returns the metrics dict."""
    settings.validate()
    thr = read_throughput(throughput_path) if throughput_path and Path(throughput_path).exists() else None
    with read_particles(particles_path) as pf:
        return _run_core(settings, outdir, H5Source(pf), thr, scene_text)


def run_dumps(settings: CGSettings, outdir, pattern, timestep_size: float, time_offset: float = 0.0,
              scene_text: str = "", max_jump: float | None = None) -> dict:
    """The stage on LIGGGHTS ``dump custom`` files matching the glob ``pattern`` (see ``coarse_grain.inputs``);
    the throughput at the monitoring planes (``diagnostic_planes`` and the CG plane) is counted from the frames
    (``max_jump``: see ``crossing_throughput``; set it for periodic boxes)."""
    settings.validate()
    src = FramesSource(liggghts_series(pattern, timestep_size, time_offset))
    planes = sorted(set(settings.diagnostic_planes) | {settings.plane_z})
    thr = crossing_throughput(src.frames, planes, max_jump)
    return _run_core(settings, outdir, src, thr, scene_text)


def _run_core(settings: CGSettings, outdir, src, thr, scene_text: str) -> dict:
    t0 = time.perf_counter()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    metrics: dict = {"settings": {k: v for k, v in asdict(settings).items() if k != "extra"}}
    series = src.plane_name
    ptimes = src.plane_times
    t_ref, t_end = _window(settings, ptimes, thr)
    eps = 1e-9 * settings.period
    # phase origin: the DEM's last screw alignment before gathering (throughput.h5 attribute), else the window start
    origin = t_ref
    if settings.t_start is None and thr is not None and "phase_origin" in thr.get("attrs", {}):
        origin = float(thr["attrs"]["phase_origin"])
        if not (math.isfinite(origin) and origin <= t_ref + eps):
            raise SettingsError(f"throughput.h5: phase_origin = {origin!r} s must be finite and <= the window start "
                                f"{t_ref:.6g} s")
    fields, snaps, _ = inlet_fields_from_snapshots(settings, src.plane(t_ref - eps, t_end - eps), t_ref=origin,
                                                    t_start=t_ref)
    metrics["phase_origin"] = origin
    write_inlet_fields(outdir / "inlet_fields.h5", fields, scene_text)
    g = settings.grid()
    prof: dict = {}

    # flux consistency: time mean of ∫∫ p̄_z dA against ρ_P V̇ at the CG plane
    flux_t = snaps.momentum_density[..., 2].sum(axis=(1, 2)) * g.dx * g.dy
    root_attrs = {"z_plane": g.z_plane, "period": settings.period, "width": settings.width,
                  "rotation": settings.rotation, "rotation_sign": rotation_sign(settings.rotation),
                  "flux_cg": float(flux_t.mean())}
    metrics.update({"series": series, "n_snapshots": int(snaps.times.size), "t_ref": t_ref, "t_end": t_end,
                    "phase_bins": int(fields.phase_times.size), "n_periods": fields.n_periods,
                    "phase_method": fields.phase_method,
                    "valid_fraction": float(fields.mask.mean()), "flux_cg_kg_s": float(flux_t.mean())})

    if thr is not None:
        smooth = settings.throughput_smooth if settings.throughput_smooth is not None else settings.period
        if "phase" in thr and np.any(np.isin(thr["phase"], (2, 3))):
            ts = thr["times"][np.isin(thr["phase"], (2, 3))]
            win = (float(ts[0]), float(ts[-1]))
        else:
            win = (t_ref, t_end)
        dev = throughput_deviation(thr["times"], thr["volume_rate"], win, smooth, thr["plane_z"])
        prof["throughput"] = {"times": thr["times"], "plane_z": thr["plane_z"], "rate": dev["rate"],
                              "deviation": dev["deviation"], "steady": dev["steady"],
                              "attrs": {"window_start": win[0], "window_end": win[1], "smooth": smooth}}
        j = int(np.argmin(np.abs(thr["plane_z"] - g.z_plane)))
        if abs(thr["plane_z"][j] - g.z_plane) < 1e-6:
            sel = (thr["times"] > t_ref) & (thr["times"] <= t_end)
            if sel.any():
                cross = float(settings.particle_density * thr["volume_rate"][sel, j].mean())
                root_attrs["flux_crossings"] = cross
                metrics["flux_crossings_kg_s"] = cross
                if cross != 0:
                    root_attrs["flux_ratio"] = float(flux_t.mean() / cross)
                    metrics["flux_ratio"] = root_attrs["flux_ratio"]
        metrics["throughput_steady_m3_s"] = dev["steady"].tolist()

    # cylindrical profiles along z from the full snapshots of the window
    full_series = src.full_name
    lo, hi = settings.profile_z
    nb = max(1, int(round((hi - lo) / settings.profile_slice)))
    ft = src.full_times
    if np.any((ft >= t_ref - eps) & (ft <= t_end - eps)):
        fsnaps = src.full(t_ref - eps, t_end - eps)  # streamed, never all in memory
    else:  # coarse full interval: use the last full snapshot
        fsnaps = src.full(float(ft[-1]), float(ft[-1]))
    cyl = cylindrical_profiles(fsnaps, np.linspace(lo, hi, nb + 1), axis_xy=settings.axis_xy,
                               rotation=settings.rotation)
    prof["cylindrical"] = {k: cyl[k] for k in ("z_edges", "z", "v_r", "v_phi", "v_z", "mass", "valid")}
    prof["cylindrical"]["attrs"] = {"n_snapshots": cyl["n_snapshots"], "series": full_series}

    # v(t) on the diagnostic planes
    ts = plane_time_series(src.plane(t_ref - eps, t_end - eps), settings.diagnostic_planes,
                           settings.width)
    npl = len(settings.diagnostic_planes)
    per, freq, dphi = np.zeros(npl), np.zeros(npl), np.zeros(npl)
    valid = np.all(ts["count"] > 0, axis=0)
    for k in range(npl):
        if valid[k] and ts["times"].size >= 8:
            d = dominant_period(ts["times"], ts["velocity"][:, k, 0], ts["velocity"][:, k, 1])
            per[k], freq[k], dphi[k] = d["period"], d["frequency"], d["phase_difference"]
        else:
            valid[k] = False
    prof["planes"] = {"z": ts["planes_z"], "times": ts["times"], "velocity": ts["velocity"], "mass": ts["mass"],
                      "count": ts["count"], "period": per, "frequency": freq, "phase_difference": dphi,
                      "valid": valid, "attrs": {"half_width": ts["half_width"]}}
    metrics["plane_period_s"] = per.tolist()
    metrics["plane_phase_difference_rad"] = dphi.tolist()
    sig, sig_metrics = plane_signal_metrics(settings, ts, valid, thr, t_ref, t_end, origin)
    if sig:
        prof["screw_signal"] = sig
    metrics["screw_signal"] = sig_metrics
    if fields.harmonic is not None:
        metrics["inlet_harmonic"] = inlet_harmonic_metrics(settings, fields, snaps, t_ref, t_end, origin)

    # one snapshot for fig. 3.7: the plane snapshot nearest the middle of the window
    i = int(np.argmin(np.abs(snaps.times - 0.5 * (t_ref + t_end))))
    vel_i, mask_i = snaps.velocity(settings.mask_density)
    gi = int(np.argmin(np.abs(ptimes - snaps.times[i])))
    raw = src.plane_snapshot(gi)
    near = np.abs(np.asarray(raw["position"], float)[:, 2] - g.z_plane) <= settings.width
    prof["snapshot"] = {"x": g.x, "y": g.y, "mass_density": snaps.mass_density[i], "velocity": vel_i[i],
                        "mask": mask_i[i], "particle_position": np.asarray(raw["position"], float)[near],
                        "particle_velocity": np.asarray(raw["velocity"], float)[near],
                        "particle_radius": np.asarray(raw["radius"], float)[near],
                        "attrs": {"time": float(snaps.times[i]), "grid_length": settings.grid_length,
                                  "chamber_width": settings.chamber_width or 0.0}}
    write_profiles(outdir / "profiles.h5", prof, scene_text, root_attrs)
    metrics["wall_time_s"] = time.perf_counter() - t0
    return metrics


def run(scene, outdir, *, dem_dir=None, settings: CGSettings | None = None) -> dict:
    """``rollcomp cg SCENE``: read ``<dem_dir>/particles.h5`` and ``throughput.h5``, write the CG outputs."""
    settings = settings or settings_from_scene(scene)
    outdir = Path(outdir)
    dem_dir = Path(dem_dir) if dem_dir is not None else outdir.parent / "dem"

    scene_text = resolved_yaml(scene)
    return run_files(settings, outdir, dem_dir / "particles.h5", dem_dir / "throughput.h5", scene_text)
