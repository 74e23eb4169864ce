"""FEM figures (thesis figs. 3.13–3.15, and ``fem_periods``, the march to the periodic state): pure matplotlib
functions (arrays in, PNG out) and thin ``figN(scene, root, out)`` wrappers that read ``results/<scene>/fem/nip.h5``
(``fem_periods``: ``fem/metrics.json``).

No pyplot (Agg canvas).  Lengths in cm, velocities in cm/s, pressures in MPa as in the thesis; arrays are SI.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from fem.side_to_side import verdict
from pipeline.contracts.nip import read_nip

from . import caption as _caption
from .save import save_png

__all__ = ["plot_inlet_vz_phases", "plot_outlet_two_times", "plot_ribbon_maps", "plot_period_budget", "fig3_13",
           "fig3_14", "fig3_15", "fem_periods"]

CM, MPA = 100.0, 1e-6
DPI = 130


def _nearest(times, t):
    return int(np.argmin(np.abs(np.asarray(times) - t)))


def plot_inlet_vz_phases(out, *, x, y, times, inlet_vz, period, caption=""):
    """Fig. 3.13: FEM inlet v_z over (x, y) at t* = 0, T_S/3, 2T_S/3 of the last recorded period."""
    times = np.asarray(times)
    t_last = times[-1] - period
    fig = Figure(figsize=(13, 4.2))
    axs = fig.subplots(1, 3)
    sel = [_nearest(times, t_last + f * period) for f in (0.0, 1 / 3, 2 / 3)]
    v = np.asarray(inlet_vz)[sel] * CM
    lo, hi = float(v.min()), float(v.max() if v.max() > v.min() else v.min() + 1e-6)
    X, Y = np.meshgrid(np.asarray(x) * CM, np.asarray(y) * CM)
    for ax, k, lab in zip(axs, sel, ("a) t* = 0", "b) t* = T_S/3", "c) t* = 2T_S/3")):
        m = ax.pcolormesh(X, Y, np.asarray(inlet_vz)[k] * CM, shading="gouraud", cmap="jet", vmin=lo, vmax=hi)
        ax.set_aspect("equal")
        ax.set_xlabel("x [cm]")
        ax.set_ylabel("y [cm]")
        ax.set_title(f"{lab} (t = {times[k]:.3f} s)", fontsize=9)
    fig.colorbar(m, ax=list(axs), label="$v_z$ [cm/s]", shrink=0.85)
    if caption:
        fig.suptitle(caption, fontsize=9)
    return save_png(fig, out, DPI)


def plot_outlet_two_times(out, *, x, roll_angle, times, t_pick, velocity_z_mid, pressure_upper, pressure_lower,
                          density_mid, caption=""):
    """Fig. 3.14: axial velocity (y = 0), contact pressure (mean of both rolls) and relative density (y = 0) over
    (x, roll angle) near the outlet at two times (columns)."""
    times = np.asarray(times)
    sel = [_nearest(times, t) for t in t_pick]
    fig = Figure(figsize=(10, 10))
    axs = fig.subplots(3, 2, squeeze=False)
    X, A = np.meshgrid(np.asarray(x) * CM, np.degrees(roll_angle))
    p = 0.5 * (np.asarray(pressure_upper) + np.asarray(pressure_lower)) * MPA
    rows = ((np.asarray(velocity_z_mid) * CM, "$v_z$ [cm/s]", "viridis"), (p, "contact pressure [MPa]", "jet"),
            (np.asarray(density_mid), "relative density [-]", "jet"))
    for r, (data, lab, cmap) in enumerate(rows):
        lo, hi = float(np.min(data[sel])), float(np.max(data[sel]))
        hi = hi if hi > lo else lo + 1e-9
        for c, k in enumerate(sel):
            ax = axs[r, c]
            m = ax.pcolormesh(X, A, data[k], shading="gouraud", cmap=cmap, vmin=lo, vmax=hi)
            ax.set_xlabel("x [cm]")
            ax.set_ylabel("roll angle [deg]")
            if r == 0:
                ax.set_title(f"t = {times[k]:.2f} s", fontsize=10)
        fig.colorbar(m, ax=list(axs[r]), label=lab, shrink=0.85)
    if caption:
        fig.suptitle(caption, fontsize=9)
    return save_png(fig, out, DPI)


def plot_ribbon_maps(out, *, x, times, density_gap, pressure_gap, x_A, x_B, band=None, caption="", side=None,
                     period=None, n_shown=2):
    """Fig. 3.15: ribbon maps of a) relative density and b) contact pressure at the minimum gap over width and time
    (the last ``n_shown`` screw periods when ``period`` is given), with the A and B lines, and their traces;
    ``band`` (the FEM metrics' ``noise_band``) shades the traces' 95 % band from the DEM sampling noise over the
    period it covers; ``side`` (metrics ``side_to_side``) adds the A − B difference with its first harmonic, its
    band and whether it is resolved."""
    times = np.asarray(times, float)
    keep = times >= times[-1] - n_shown * period - 1e-9 * period if period else np.ones(len(times), bool)
    times, density_gap, pressure_gap = times[keep], np.asarray(density_gap)[keep], np.asarray(pressure_gap)[keep]
    ncol = 3 if side else 2
    fig = Figure(figsize=(15 if side else 12, 8), layout="constrained")   # upper x labels clear the lower titles
    axs = fig.subplots(2, ncol, gridspec_kw={"width_ratios": [2.2, 1, 1][:ncol]})
    X, T = np.meshgrid(np.asarray(x) * CM, np.asarray(times))
    for r, (data, lab, sc) in enumerate(((density_gap, "relative density [-]", 1.0),
                                         (pressure_gap, "contact pressure [MPa]", MPA))):
        d = np.asarray(data) * sc
        m = axs[r, 0].pcolormesh(X, T, d, shading="gouraud", cmap="jet")
        for xx, name in ((x_A, "A"), (x_B, "B")):
            axs[r, 0].axvline(xx * CM, color="w", lw=1.2, ls="--")
            axs[r, 0].text(xx * CM, T.max(), name, color="k", ha="center", va="bottom")
            trace = np.array([np.interp(xx, x, row) for row in d])
            line, = axs[r, 1].plot(times, trace, label=name)
            key = f"{('density', 'pressure')[r]}_{name}_half_width"
            if band and key in band:
                tb = np.asarray(band["times_s"], float)
                hw = np.asarray(band[key], float) * sc
                mid = np.interp(tb, times, trace)
                axs[r, 1].fill_between(tb, mid - hw, mid + hw, color=line.get_color(), alpha=0.3, lw=0,
                                       label=f"{name}: 95 % band, DEM noise ({band['replicates']} FEM reruns)")
        axs[r, 0].set_xlabel("x [cm]")
        axs[r, 0].set_ylabel("t [s]")
        fig.colorbar(m, ax=axs[r, 0], label=lab)
        axs[r, 1].set_xlabel("t [s]")
        axs[r, 1].set_ylabel(lab)
        axs[r, 1].legend(fontsize=7)
        axs[r, 0].set_title(("a) ", "b) ")[r] + lab, fontsize=9)
        if side:
            q = ("density", "pressure")[r]
            tr = [np.array([np.interp(xx, x, row) for row in d]) for xx in (x_A, x_B)]
            _plot_difference(axs[r, 2], times, tr[0] - tr[1], side.get(q), band, q, sc, lab, period)
    if caption:
        fig.suptitle(caption, fontsize=9)
    return save_png(fig, out, DPI)


def _plot_difference(ax, times, diff, rec, band, q, sc, lab, period):
    """The A − B panel of fig. 3.15: the difference, its fitted first harmonic and the 95 % DEM-noise band."""
    line, = ax.plot(times, diff, color="k", lw=1.2, label="A − B")
    if rec and period:
        tt = np.linspace(times[0], times[-1], 200)
        w = 2 * np.pi / period
        ax.plot(tt, sc * (rec["mean_difference"] + rec["amplitude"] * np.sin(w * tt + rec["phase_rad"])), "--",
                color="C3", label="first harmonic at ω_S")
    ra, rb = (band.get(f"{q}_{s}_replicates") if band else None for s in ("A", "B"))
    if ra is not None and rb is not None and len(ra) >= 2:
        from scipy import stats
        dg = (np.asarray(ra, float) - np.asarray(rb, float)) * sc
        G = len(dg)
        hw = stats.t.ppf(0.975, G - 1) * np.sqrt((G - 1) / G * np.sum((dg - dg.mean(axis=0)) ** 2, axis=0))
        tb = np.asarray(band["times_s"], float)
        mid = np.interp(tb, times, diff)
        ax.fill_between(tb, mid - hw, mid + hw, color="0.6", alpha=0.4, lw=0, label="95 % band, DEM noise")
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"A − B, {lab}")
    if rec:
        hw_a = rec.get("amplitude_half_width")
        ax.set_title(f"A − B: A₁ = {sc * rec['amplitude']:.3g}" + (f" ± {sc * hw_a:.2g}" if hw_a is not None else "")
                     + f", φ₁ = {rec['phase_rad']:+.2f} rad: {verdict(rec)}", fontsize=8)
    ax.legend(fontsize=7)


def plot_period_budget(out, *, budget, tolerance=0.01, caption="", periodic=None):
    """The FEM's march to its periodic state, one point per screw period k (metrics.json ``period_budget``):
    (a) the mass budget over the inflow of the period — storage d/dt ∫ρ dx, clip (the density clip's sink) and
    outflow − 1, with the ± tolerance of the periodic criterion, and the mass the conserving density ceiling moved
    (kept, so not a budget term); (b) the period's mean ribbon density and mean peak roll pressure.  In the periodic
    state storage → 0 and outflow + clip → 1."""
    k = np.array([b["period"] for b in budget], float)
    val = lambda key: np.array([np.nan if b.get(key) is None else b[key] for b in budget], float)  # noqa: E731
    fig = Figure(figsize=(10, 6.5))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.axhspan(-100 * tolerance, 100 * tolerance, color="0.9", label=f"±{100 * tolerance:g} % (periodic criterion)")
    a1.plot(k, 100 * val("storage_over_inflow"), "o-", label="storage / inflow")
    a1.plot(k, 100 * val("clipped_over_inflow"), "s-", label="clipped / inflow")
    a1.plot(k, 100 * (val("outflow_over_inflow") - 1), "^-", label="outflow / inflow − 1")
    if any(b.get("ribbon_map_change") is not None for b in budget):
        a1.plot(k, 100 * val("ribbon_map_change"), "d-", color="C4", label="ribbon-map change\nfrom the period before")
    if periodic and periodic.get("reached") and periodic.get("periods_to_reach"):
        kp = float(periodic["periods_to_reach"])
        cpu = periodic.get("cpu_time_march_s")
        a1.axvline(kp, color="C2", lw=1.2, ls="--")
        a1.text(kp, a1.get_ylim()[1], f" periodic after {kp:.0f} periods" + (
            f"\n ({cpu:.0f} s CPU)" if isinstance(cpu, (int, float)) and np.isfinite(cpu) else ""),
            va="top", ha="left", fontsize=8, color="C2")
    if any(b.get("moved_over_inflow") for b in budget):    # kept by the conserving ceiling: not a budget term
        a1.plot(k, 100 * val("moved_over_inflow"), "x:", color="0.4",
                label="moved by the density ceiling / inflow\n(kept, placed by the limiter)")
    a1.axhline(0, color="k", lw=0.6)
    a1.set_ylabel("per screw period [%]")
    a1.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    a1.set_title("a) mass budget of each screw period", fontsize=9)
    a2.plot(k, val("ribbon_density_mean"), "o-", color="C0")
    a2.set_ylabel("mean ribbon density ρ_gap", color="C0")
    a3 = a2.twinx()
    a3.plot(k, MPA * val("peak_pressure_Pa"), "s--", color="C3")
    a3.set_ylabel("mean peak pressure [MPa]", color="C3")
    a2.set_xlabel("screw period k")
    a2.xaxis.set_major_locator(MaxNLocator(integer=True))    # k is a count: ticks 1, 2, 3, not 1.25
    a2.set_title("b) ribbon density and peak roll pressure", fontsize=9)
    fig.subplots_adjust(right=0.72, hspace=0.3)
    if caption:
        fig.suptitle(caption, fontsize=9)
    return save_png(fig, out, DPI)


# ------------------------------------------------------------------ registry wrappers
def _read(root):
    return read_nip(Path(root) / "fem" / "nip.h5")


def _period(scene, d):
    try:
        return float(scene.device.screw.period)
    except AttributeError:
        return float(d.times[-1] - d.times[0]) or 1.0


def fig3_13(scene, root, out):
    d = _read(root)
    if "inlet_velocity_z" not in d.extra:
        raise LookupError("nip.h5 has no extra/inlet_velocity_z (older FEM output)")
    return plot_inlet_vz_phases(out, x=d.x, y=np.asarray(d.extra["inlet_y"])[0], times=d.times,
                                inlet_vz=d.extra["inlet_velocity_z"], period=_period(scene, d),
                                caption=_caption(scene))


def fig3_14(scene, root, out):
    d = _read(root)
    if "velocity_z_mid" not in d.extra:
        raise LookupError("nip.h5 has no extra/velocity_z_mid (older FEM output)")
    t = np.asarray(d.times)
    picks = (t[0] + 0.6 * (t[-1] - t[0]), t[-1])
    return plot_outlet_two_times(out, x=d.x, roll_angle=d.roll_angle, times=t, t_pick=picks,
                                 velocity_z_mid=d.extra["velocity_z_mid"], pressure_upper=d.pressure_upper,
                                 pressure_lower=d.pressure_lower, density_mid=d.extra["density_mid"],
                                 caption=_caption(scene))


def fig3_15(scene, root, out):
    d = _read(root)
    p_gap = 0.5 * (np.max(d.pressure_upper, axis=1) + np.max(d.pressure_lower, axis=1))   # peak over the angle
    import json
    band = side = None
    try:
        m = json.loads((Path(root) / "fem" / "metrics.json").read_text())
        band, side = m.get("noise_band"), m.get("side_to_side")
    except (OSError, ValueError, AttributeError):
        band = side = None
    return plot_ribbon_maps(out, x=d.x, times=d.times, density_gap=d.density_gap, pressure_gap=p_gap, x_A=d.x_A,
                            x_B=d.x_B, band=band if isinstance(band, dict) else None, caption=_caption(scene),
                            side=side if isinstance(side, dict) else None, period=_period(scene, d))


def fem_periods(scene, root, out):
    import json
    p = Path(root) / "fem" / "metrics.json"
    try:
        m = json.loads(p.read_text())
        budget = m["period_budget"]
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise LookupError(f"{p}: no usable period_budget ({type(e).__name__}: {e})") from None
    if not isinstance(budget, list) or not budget or not all(isinstance(b, dict) and "period" in b for b in budget):
        raise LookupError(f"{p}: period_budget is empty or malformed")
    return plot_period_budget(out, budget=budget, tolerance=float(scene.fem.periodic_tolerance),
                              caption=_caption(scene), periodic=m.get("periodic_state"))
