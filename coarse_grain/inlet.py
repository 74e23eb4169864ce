"""The phase-averaged inlet fields of the CG plane (thesis 3.3.1): each snapshot coarse-grained on the grid, then
averaged over N screw periods, either in eq. 3.11's phase bins or by the harmonic fit of ``coarse_grain.harmonic``
(fields a_0 + Σ_k a_k cos kω(t − t_ref) + b_k sin kω(t − t_ref); densities kg/m³, kg/(m² s); velocity m/s)."""
from __future__ import annotations

import numpy as np

from pipeline.contracts.inlet_fields import InletFields, InletHarmonics

from .fields import coarse_grain, velocity_from_densities
from .harmonic import (HarmonicError, benjamini_hochberg, group_replicates, harmonic_fit, linearised_velocity)
from .phase import bins_from_spacing, phase_average
from .settings import CGSettings, SettingsError

__all__ = ["inlet_fields_from_snapshots", "inlet_fields_from_snapshots_of"]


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


def _replicates(settings: CGSettings, ts, rho, mom, t_ref) -> dict:
    """The delete-a-group jackknife fits of ρ and p that carry the DEM noise through the FEM (``noise_groups``)."""
    G = settings.noise_groups
    if G == 0:
        return {}
    kw = dict(omega=settings.omega, order=settings.harmonics, t_ref=t_ref, groups=G, trend=settings.trend)
    return {"replicates_mass_density": group_replicates(ts, rho, **kw),
            "replicates_momentum_density": group_replicates(ts, mom, **kw)}
