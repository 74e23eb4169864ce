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
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .diagnostics import cylindrical_profiles, dominant_period, plane_time_series, rotation_sign, throughput_deviation
from .fields import MODES, coarse_grain, velocity_from_densities
from .grid import PlaneGrid, check_width
from .kernels import KERNELS
from .harmonic import (HarmonicError, benjamini_hochberg, cross_validate_order, group_replicates, harmonic_fit,
                       linearised_velocity)
from .screw_signal import STABILITY_LEVEL, phase_lag, series_signal
from .phase import RULES, bins_from_spacing, phase_average
from .profiles import write_profiles

__all__ = ["CGSettings", "SettingsError", "settings_from_scene", "run", "run_files", "run_dumps", "crossing_throughput",
           "inlet_fields_from_snapshots", "inlet_fields_from_snapshots_of", "PHASE_METHODS"]


class SettingsError(ValueError):
    """A CG setting is out of range."""


PHASE_METHODS = ("harmonic", "bins")


@dataclass(frozen=True)
class CGSettings:
    """Parameters of the CG stage, SI units (defaults: the thesis, 3.2.5 and 3.3.1)."""

    plane_z: float = 0.15                    # m, CG plane (z1)
    grid_length: float = 0.05                # m, side l of the square grid region
    n_x: int = 39                            # nodes along x
    n_y: int = 25                            # nodes along y
    center_xy: tuple = (0.0, 0.0)            # m, grid centre
    kernel: str = "lucy"
    mode: str = "plane"
    width: float = 2.25e-3                   # m, Δ = 2.5 r_P
    slab_thickness: float | None = None      # m, slab mode only (default 2Δ)
    mask_density: float = 78.0               # kg/m³ (0.05 ρ_P)
    n_periods: int = 5                       # N, eq. 3.11
    phase_bins: int | None = None            # default round(T_S/Δt)
    phase_rule: str = "linear"               # off-grid output times (coarse_grain.phase)
    phase_method: str = "harmonic"          # "harmonic" (coarse_grain.harmonic) or "bins" (eq. 3.11)
    harmonics: int = 1                       # K, harmonic method
    trend: bool = False                      # linear drift term, harmonic method
    significance: float = 0.05               # α of the first-harmonic test
    blocks_per_period: int = 4               # jackknife blocks per T_S
    noise_groups: int = 4                    # G delete-a-group replicates of the fit for the FEM's noise band (0: none)
    omega: float = 48 * 2 * math.pi / 60     # rad/s, ω_S
    rotation: str = "clockwise"              # seen with the flow coming towards the viewer
    chamber_width: float | None = 0.06       # m, w of eq. 3.10 (None: no side walls)
    max_radius: float = 0.99e-3              # m, max r_j of eq. 3.10
    particle_density: float = 1560.0         # kg/m³, ρ_P (flux check: ρ_P V̇)
    diagnostic_planes: tuple = (0.12, 0.15, 0.165)   # m, z0, z1, z2 (fig. 3.10)
    profile_z: tuple = (0.0, 0.21)           # m, axial range of the cylindrical profiles
    profile_slice: float = 0.002             # m, axial slice width (chapter 2: 2 mm)
    axis_xy: tuple = (0.0, 0.0)              # m, screw axis
    throughput_smooth: float | None = None   # s, moving average of V̇ before eq. 3.9 (default T_S)
    t_start: float | None = None             # s, start of the phase-average window (default: see _window)
    extra: dict = field(default_factory=dict)

    @property
    def period(self) -> float:
        return 2 * math.pi / self.omega

    def grid(self) -> PlaneGrid:
        return PlaneGrid(self.grid_length, self.grid_length, self.n_x, self.n_y,
                         origin=(float(self.center_xy[0]), float(self.center_xy[1]), float(self.plane_z)))

    def validate(self) -> "CGSettings":
        def pos(name):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise SettingsError(f"cg setting {name}={v!r} must be a finite positive number")
        for n in ("grid_length", "width", "omega", "particle_density", "profile_slice"):
            pos(n)
        if self.kernel not in KERNELS:
            raise SettingsError(f"cg setting kernel={self.kernel!r}; allowed: {', '.join(KERNELS)}")
        if self.mode not in MODES:
            raise SettingsError(f"cg setting mode={self.mode!r}; allowed: {', '.join(MODES)}")
        if self.phase_rule not in RULES:
            raise SettingsError(f"cg setting phase_rule={self.phase_rule!r}; allowed: {', '.join(RULES)}")
        rotation_sign(self.rotation)
        if not (math.isfinite(self.mask_density) and self.mask_density >= 0):
            raise SettingsError(f"cg setting mask_density={self.mask_density!r} must be ≥ 0 kg/m³")
        if not (isinstance(self.n_periods, int) and self.n_periods >= 1):
            raise SettingsError(f"cg setting n_periods={self.n_periods!r} must be an integer ≥ 1")
        if self.phase_method not in PHASE_METHODS:
            raise SettingsError(f"cg setting phase_method={self.phase_method!r}; allowed: {', '.join(PHASE_METHODS)}")
        if not (isinstance(self.harmonics, int) and self.harmonics >= 1):
            raise SettingsError(f"cg setting harmonics={self.harmonics!r} must be an integer ≥ 1")
        if not (isinstance(self.noise_groups, int) and (self.noise_groups == 0 or self.noise_groups >= 2)):
            raise SettingsError(f"cg setting noise_groups={self.noise_groups!r} must be 0 or an integer ≥ 2")
        if not (0 < self.significance < 0.5):
            raise SettingsError(f"cg setting significance={self.significance!r} must be in (0, 0.5)")
        if self.profile_z[1] <= self.profile_z[0]:
            raise SettingsError(f"cg setting profile_z={self.profile_z!r} must be an increasing pair in m")
        check_width(self.grid(), self.width, self.chamber_width, self.max_radius)
        return self


def settings_from_scene(scene) -> CGSettings:
    """Read ``scene.cg.*``, ``scene.device.*``, ``scene.particles.*`` into a ``CGSettings``."""
    cg, dev, part = scene.cg, scene.device, scene.particles
    planes = getattr(dev, "planes", None)
    z1 = cg.plane_z if cg.plane_z is not None else (planes.z1 if planes is not None else dev.screw.length)
    diag = (planes.z0, planes.z1, planes.z2) if planes is not None else (0.5 * dev.screw.length,)
    z_end = planes.z4 if planes is not None else dev.screw.length
    chamber = getattr(dev, "chamber", None)
    return CGSettings(
        plane_z=float(z1), grid_length=float(cg.grid.size), n_x=int(cg.grid.nx), n_y=int(cg.grid.ny),
        center_xy=(float(cg.grid.center_x), float(cg.grid.center_y)), kernel=cg.kernel, mode=cg.mode,
        width=float(cg.width_factor * part.radius), slab_thickness=getattr(cg, "slab_thickness", None),
        mask_density=float(cg.mask_threshold * part.density), n_periods=int(cg.n_periods),
        phase_bins=cg.phase_bins, phase_rule=getattr(cg, "phase_rule", "linear"),
        phase_method=cg.phase_method, harmonics=int(cg.harmonics), trend=bool(cg.trend),
        significance=float(cg.significance), blocks_per_period=int(cg.blocks_per_period),
        noise_groups=int(cg.noise_groups),
        omega=float(dev.screw.omega), rotation=dev.screw.rotation,
        chamber_width=float(chamber.width) if chamber is not None else None,
        max_radius=float(part.r_max), particle_density=float(part.density),
        diagnostic_planes=tuple(float(z) for z in diag), profile_z=(0.0, float(z_end)),
        profile_slice=float(getattr(cg, "profile_slice", 0.002)),
        t_start=None if getattr(cg, "t_start", None) is None else float(cg.t_start),
    ).validate()


def inlet_fields_from_snapshots(settings: CGSettings, snapshots, t_ref: float | None = None,
                                t_start: float | None = None):
    """CG every snapshot on the settings' grid and phase-average over N periods from ``t_start`` (default
    ``t_ref``) with the phase measured from ``t_ref``: (InletFields, SnapshotFields, PhaseAveraged of the bins or
    None for the harmonic fit). ``settings.phase_method`` picks the harmonic fit or eq. 3.11's bins."""
    g = settings.grid()
    snaps = coarse_grain(g, snapshots, kernel=settings.kernel, width=settings.width, mode=settings.mode,
                         slab_thickness=settings.slab_thickness)
    return inlet_fields_from_snapshots_of(settings, snaps, t_ref, t_start)


def inlet_fields_from_snapshots_of(settings: CGSettings, snaps, t_ref: float | None = None,
                                   t_start: float | None = None):
    """The phase average of already coarse-grained snapshot fields (``SnapshotFields``); see
    :func:`inlet_fields_from_snapshots`."""
    from pipeline.contracts.inlet_fields import InletFields

    g = settings.grid()
    if settings.phase_method == "harmonic":
        return _harmonic_inlet(settings, snaps, t_ref, t_start) + (None,)
    pa = phase_average(snaps.times, snaps.mass_density, snaps.momentum_density, period=settings.period,
                       threshold=settings.mask_density, n_bins=settings.phase_bins, n_periods=settings.n_periods,
                       t_ref=t_ref, t_start=t_start, rule=settings.phase_rule,
                       extra={"volume_fraction": snaps.volume_fraction, "count": snaps.count.astype(float)})
    fields = InletFields(x=g.x, y=g.y, z_plane=g.z_plane, period=settings.period, phase_times=pa.phase_times,
                         mass_density=pa.mass_density, momentum_density=pa.momentum_density, velocity=pa.velocity,
                         mask=pa.mask, volume_fraction=pa.extra["volume_fraction"], count=pa.extra["count"],
                         kernel=settings.kernel, width=settings.width, n_periods=pa.n_periods, phase_method="bins")
    return fields, snaps, pa


def _harmonic_inlet(settings: CGSettings, snaps, t_ref, t_start):
    """The harmonic phase average of the snapshot fields over [t_start, t_start + N T_S): (InletFields, snaps);
    the phase snapshots of the contract are the fit evaluated at round(T_S/Δt) (or ``phase_bins``) phases."""
    from pipeline.contracts.inlet_fields import InletFields, InletHarmonics

    T, N = settings.period, settings.n_periods
    t = snaps.times
    t_ref = float(t[0]) if t_ref is None else float(t_ref)
    t0 = t_ref if t_start is None else float(t_start)
    eps = 1e-9 * T
    sel = np.flatnonzero((t >= t0 - eps) & (t < t0 + N * T - eps))
    dt = float(np.median(np.diff(t))) if t.size > 1 else T
    if sel.size == 0 or t[sel[-1]] + dt < t0 + N * T - 1e-6 * T:
        raise SettingsError(f"cg: n_periods = {N} needs {N * T:.6g} s of plane snapshots from t = {t0:.6g} s; the "
                            f"record ends at {t[-1]:.6g} s")
    ts = t[sel]
    kw = dict(omega=settings.omega, order=settings.harmonics, t_ref=t_ref, trend=settings.trend,
              blocks_per_period=settings.blocks_per_period, min_periods=min(2.0, float(N)))
    try:
        f_rho = harmonic_fit(ts, snaps.mass_density[sel], **kw)
        f_p = harmonic_fit(ts, snaps.momentum_density[sel], **kw)
        f_nu = harmonic_fit(ts, snaps.volume_fraction[sel], **kw)
        f_n = harmonic_fit(ts, snaps.count[sel].astype(float), **kw)
        gv, valid0 = linearised_velocity(ts, snaps.mass_density[sel], snaps.momentum_density[sel], f_rho.coef[0],
                                         f_p.coef[0], settings.mask_density)
        f_v = harmonic_fit(ts, gv, **kw)
    except HarmonicError as exc:
        raise SettingsError(f"cg harmonic phase average: {exc}") from exc
    pv = f_v.p_value(1)
    pv = np.where(valid0[..., None], pv, 1.0)
    resolved = np.stack([benjamini_hochberg(pv[..., c], settings.significance, valid0) for c in range(3)], axis=-1)
    nb = settings.phase_bins or bins_from_spacing(ts, T)
    phases = np.arange(nb) * (T / nb)
    rho = np.maximum(f_rho.evaluate(phases + t_ref), 0.0)
    mom = f_p.evaluate(phases + t_ref)
    vel, mask = velocity_from_densities(rho, mom, settings.mask_density)
    harmonic = InletHarmonics(
        order=settings.harmonics, omega=settings.omega, n_blocks=f_rho.n_blocks, alpha=settings.significance,
        mask_density=settings.mask_density, mass_density=f_rho.periodic_coef(), momentum_density=f_p.periodic_coef(),
        volume_fraction=f_nu.periodic_coef(), count=f_n.periodic_coef(),
        velocity=np.where(valid0[None, ..., None], f_v.periodic_coef(), 0.0),
        mass_density_stderr=f_rho.stderr()[: 2 * settings.harmonics + 1],
        momentum_density_stderr=f_p.stderr()[: 2 * settings.harmonics + 1],
        velocity_stderr=f_v.stderr()[: 2 * settings.harmonics + 1], velocity_p_value=pv, velocity_resolved=resolved,
        **_replicates(settings, ts, snaps.mass_density[sel], snaps.momentum_density[sel], t_ref))
    g = settings.grid()
    fields = InletFields(x=g.x, y=g.y, z_plane=g.z_plane, period=T, phase_times=phases, mass_density=rho,
                         momentum_density=mom, velocity=vel, mask=mask,
                         volume_fraction=np.maximum(f_nu.evaluate(phases + t_ref), 0.0),
                         count=np.maximum(f_n.evaluate(phases + t_ref), 0.0), kernel=settings.kernel,
                         width=settings.width, n_periods=int(N), phase_method="harmonic", harmonic=harmonic)
    return fields, snaps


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


class _H5Source:
    """Particle series of an open particles.h5: ``plane`` (every output step) and ``full`` (coarse)."""

    def __init__(self, pf):
        from .inputs import particles_series
        self._pf, self._series = pf, particles_series
        self.plane_name = "plane" if "plane" in pf.groups else "full"
        self.full_name = "full" if "full" in pf.groups else self.plane_name
        self.plane_times = pf.groups[self.plane_name].times
        self.full_times = pf.groups[self.full_name].times

    def plane(self, t0, t1):
        return self._series(self._pf, self.plane_name, t0, t1)

    def full(self, t0, t1):
        return self._series(self._pf, self.full_name, t0, t1)

    def plane_snapshot(self, i):
        return self._pf.groups[self.plane_name].snapshot(i)


class _FramesSource:
    """An in-memory list of (t, columns) frames (LIGGGHTS dumps): every frame serves both series."""

    def __init__(self, frames):
        self.frames = list(frames)
        if not self.frames:
            raise SettingsError("no particle frames to coarse-grain")
        self.plane_name = self.full_name = "frames"
        self.plane_times = self.full_times = np.array([t for t, _ in self.frames])

    def plane(self, t0, t1):
        return ((t, c) for t, c in self.frames if t0 <= t <= t1)

    full = plane

    def plane_snapshot(self, i):
        return self.frames[i][1]


def crossing_throughput(frames, planes_z, max_jump: float | None = None) -> dict:
    """V̇(z;t) (m³/s) from consecutive frames: the signed volume of particles (matched by ``ids``) whose z passed
    a plane (z_prev < z_p ≤ z_next counts +, the reverse −) during the interval, divided by its length; the
    throughput.h5 definition, for inputs (LIGGGHTS dumps) that come without one. Particles whose z changed by more
    than ``max_jump`` (m) between frames were wrapped by a periodic boundary or reinserted and are not counted."""
    zp = np.asarray(planes_z, float)
    T, Q = [], []
    prev = None
    for t, c in frames:
        if "ids" not in c:
            raise SettingsError("frames need an 'id' column to count plane crossings")
        cur = (float(t), np.asarray(c["ids"]), np.asarray(c["position"], float)[:, 2],
               4.0 / 3.0 * math.pi * np.asarray(c["radius"], float) ** 3)
        if prev is not None:
            _, ia, ib = np.intersect1d(prev[1], cur[1], return_indices=True)
            za, zb, vol = prev[2][ia], cur[2][ib], cur[3][ib]
            if max_jump is not None:
                ok = np.abs(zb - za) <= max_jump
                za, zb, vol = za[ok], zb[ok], vol[ok]
            up = (za[:, None] < zp) & (zb[:, None] >= zp)
            down = (za[:, None] >= zp) & (zb[:, None] < zp)
            Q.append(((up.astype(float) - down) * vol[:, None]).sum(axis=0) / (cur[0] - prev[0]))
            T.append(cur[0])
        prev = cur
    if not T:
        raise SettingsError("need at least 2 frames to count plane crossings")
    return {"times": np.asarray(T), "plane_z": zp, "volume_rate": np.asarray(Q)}


def run_files(settings: CGSettings, outdir, particles_path, throughput_path=None, scene_text: str = "") -> dict:
    """The stage on explicit files (``run`` resolves them from the scene); returns the metrics dict."""
    from pipeline.contracts.particles import read_particles
    from pipeline.contracts.throughput import read_throughput

    settings.validate()
    thr = read_throughput(throughput_path) if throughput_path and Path(throughput_path).exists() else None
    with read_particles(particles_path) as pf:
        return _run_core(settings, outdir, _H5Source(pf), thr, scene_text)


def run_dumps(settings: CGSettings, outdir, pattern, timestep_size: float, time_offset: float = 0.0,
              scene_text: str = "", max_jump: float | None = None) -> dict:
    """The stage on LIGGGHTS ``dump custom`` files matching the glob ``pattern`` (see ``coarse_grain.inputs``);
    the throughput at the monitoring planes (``diagnostic_planes`` and the CG plane) is counted from the frames
    (``max_jump``: see ``crossing_throughput``; set it for periodic boxes)."""
    from .inputs import liggghts_series

    settings.validate()
    src = _FramesSource(liggghts_series(pattern, timestep_size, time_offset))
    planes = sorted(set(settings.diagnostic_planes) | {settings.plane_z})
    thr = crossing_throughput(src.frames, planes, max_jump)
    return _run_core(settings, outdir, src, thr, scene_text)


def _run_core(settings: CGSettings, outdir, src, thr, scene_text: str) -> dict:
    from pipeline.contracts.inlet_fields import write_inlet_fields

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
    sig, sig_metrics = _screw_signal(settings, ts, valid, thr, t_ref, t_end, origin)
    if sig:
        prof["screw_signal"] = sig
    metrics["screw_signal"] = sig_metrics
    if fields.harmonic is not None:
        metrics["inlet_harmonic"] = _inlet_harmonic_metrics(settings, fields, snaps, t_ref, t_end, origin)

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


def _replicates(settings: CGSettings, ts, rho, mom, t_ref) -> dict:
    """The delete-a-group jackknife fits of ρ and p that carry the DEM noise through the FEM (``noise_groups``)."""
    G = settings.noise_groups
    if G == 0:
        return {}
    kw = dict(omega=settings.omega, order=settings.harmonics, t_ref=t_ref, groups=G, trend=settings.trend)
    return {"replicates_mass_density": group_replicates(ts, rho, **kw),
            "replicates_momentum_density": group_replicates(ts, mom, **kw)}


COMPONENTS = ("v_x", "v_y", "v_z")


def _signal_record(sig: dict, k: int) -> dict:
    r = {"amplitude": float(sig["amplitude"][k]), "amplitude_ci95": float(sig["amplitude_ci"][k]),
         "phase_rad": float(sig["phase"][k]), "phase_ci95_rad": float(sig["phase_ci"][k]),
         "mean": float(sig["coef"][k, 0]), "p_value": float(sig["p_value"][k]), "resolved": bool(sig["resolved"][k]),
         "stability_p": float(sig["stability_p"][k])}
    r["stable"] = bool(not math.isfinite(r["stability_p"]) or r["stability_p"] >= STABILITY_LEVEL)
    return r


def _screw_signal(settings: CGSettings, ts: dict, valid, thr, t_ref: float, t_end: float, origin: float):
    """The first harmonic at ω_S of the plane-mean velocity and of the throughput on the diagnostic planes
    (coarse_grain/screw_signal.py): (profiles.h5 group, metrics)."""
    kw = dict(omega=settings.omega, order=settings.harmonics, t_ref=origin, alpha=settings.significance,
              blocks_per_period=settings.blocks_per_period, n_periods=settings.n_periods)
    planes = np.asarray(ts["planes_z"], float)
    npl = planes.size
    group: dict = {}
    met: dict = {"planes_z": planes.tolist(), "order": settings.harmonics, "alpha": settings.significance,
                 "omega_rad_s": settings.omega}
    t = ts["times"]
    if np.all(valid) and t.size >= 8:
        try:
            sv = series_signal(t, ts["velocity"].reshape(t.size, npl * 3), **kw)
        except HarmonicError as exc:
            met["error"] = str(exc)
            return group, met
        lag = np.array([phase_lag(sv, 3 * k, 3 * k + 1) for k in range(npl)])
        group.update({"times": t, "coef": sv["coef"].reshape(npl, 3, -1), "p_value": sv["p_value"].reshape(npl, 3),
                      "amplitude_ci": sv["amplitude_ci"].reshape(npl, 3),
                      "phase_ci": sv["phase_ci"].reshape(npl, 3),
                      "stability_p": np.nan_to_num(sv["stability_p"].reshape(npl, 3), nan=1.0),
                      "band_cov": sv["cov"][:, : 1 + 2 * settings.harmonics, : 1 + 2 * settings.harmonics]
                      .reshape(npl, 3, 1 + 2 * settings.harmonics, 1 + 2 * settings.harmonics),
                      "phase_lag_xy": lag[:, 0], "phase_lag_xy_ci": lag[:, 1],
                      "attrs": {"omega": settings.omega, "t_origin": origin, "order": settings.harmonics,
                                "alpha": settings.significance, "n_blocks": sv["n_blocks"]}})
        for c, name in enumerate(COMPONENTS):
            met[name] = [_signal_record(sv, 3 * k + c) for k in range(npl)]
        quarter = 0.5 * math.pi * rotation_sign(settings.rotation)
        met["phase_lag_vx_minus_vy_rad"] = lag[:, 0].tolist()
        met["phase_lag_vx_minus_vy_ci95_rad"] = lag[:, 1].tolist()
        met["quarter_period_lag_expected_rad"] = quarter
        met["quarter_period_lag_consistent"] = [bool(abs(math.remainder(d - quarter, 2 * math.pi)) <= h)
                                                for d, h in lag]
    if thr is not None:
        zq = np.asarray(thr["plane_z"], float)
        cols = [int(np.argmin(np.abs(zq - z))) for z in planes]
        if all(abs(zq[c] - z) < 1e-6 for c, z in zip(cols, planes)):
            sel = (thr["times"] > t_ref) & (thr["times"] <= t_end + 1e-9 * settings.period)
            try:
                sq = series_signal(thr["times"][sel], thr["volume_rate"][sel][:, cols], **kw)
                met["throughput"] = [_signal_record(sq, k) for k in range(npl)]
                group["throughput_coef"] = sq["coef"]
                group["throughput_p_value"] = sq["p_value"]
            except HarmonicError as exc:
                met["throughput_error"] = str(exc)
    return group, met


def _inlet_harmonic_metrics(settings: CGSettings, fields, snaps, t_ref: float, t_end: float, origin: float) -> dict:
    """Share of the inlet nodes whose velocity's first harmonic is resolved, and the cross-validated order."""
    h = fields.harmonic
    valid = h.velocity_nodes
    n = int(valid.sum())
    out = {"order": h.order, "n_blocks": h.n_blocks, "alpha": h.alpha, "valid_nodes": n}
    for c, name in enumerate(COMPONENTS):
        out[f"{name}_resolved_fraction"] = float(h.velocity_resolved[..., c][valid].mean()) if n else 0.0
        amp = np.hypot(h.velocity[1, ..., c], h.velocity[2, ..., c])
        out[f"{name}_first_harmonic_rms_m_s"] = float(np.sqrt(np.mean(amp[valid] ** 2))) if n else 0.0
    eps = 1e-9 * settings.period
    sel = (snaps.times >= t_ref - eps) & (snaps.times < t_end - eps)
    if settings.n_periods >= 2 and sel.sum() > 8:
        flux = snaps.momentum_density[sel][..., 2]
        cv = cross_validate_order(snaps.times[sel], flux, omega=settings.omega, t_ref=origin,
                                  orders=tuple(range(1, 6)))
        out["cross_validation"] = {"orders": cv["orders"], "relative_error": cv["relative_error"],
                                   "best_order": cv["best"], "field": "momentum density p_z at the inlet nodes"}
    return out


def run(scene, outdir, dem_dir=None, settings: CGSettings | None = None, **_ignored) -> dict:
    """``rollcomp cg SCENE``: read ``<dem_dir>/particles.h5`` and ``throughput.h5``, write the CG outputs."""
    settings = settings or settings_from_scene(scene)
    outdir = Path(outdir)
    dem_dir = Path(dem_dir) if dem_dir is not None else outdir.parent / "dem"
    from pipeline.scene import resolved_yaml  # ground floor: the scene model

    scene_text = resolved_yaml(scene)
    return run_files(settings, outdir, dem_dir / "particles.h5", dem_dir / "throughput.h5", scene_text)
