"""Coarse-graining figures (thesis figs. 3.7–3.11): pure matplotlib functions (arrays in, PNG out) and thin
``figN(scene, root, out)`` wrappers for the ``pipeline.figures`` registry that read ``results/<scene>/cg/*.h5``.

No pyplot: every figure is a ``matplotlib.figure.Figure`` drawn on an Agg canvas, so no global backend state.
Axes in cm and velocities in cm/s, as in the thesis; arrays are SI.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle
from scipy import stats

from coarse_grain.harmonic import design_matrix
from coarse_grain.keys import InletInterpolator
from coarse_grain.profiles import read_profiles
from pipeline.contracts.common import ContractError
from pipeline.contracts.inlet_fields import read_inlet_fields
from pipeline.contracts.nip import read_nip

from . import caption as _figure_caption
from .caveats import figure_note as _note
from .save import save_png

__all__ = ["plot_outlet_slice", "plot_phase_vz", "plot_cylindrical_profiles", "plot_plane_vx",
           "plot_inlet_transfer", "plot_inlet_harmonic", "fig3_7", "fig3_8", "fig3_9", "fig3_10", "fig3_11",
           "inlet_harmonic"]

CM = 100.0
DPI = 130
PLANE_COLOURS = ("tab:blue", "tab:red", "gold")


def _masked(a, mask):
    return np.ma.array(a, mask=~np.asarray(mask, bool))


def _field_panel(fig, ax, x, y, vz, mask, vmin, vmax, label="$v_z$ [cm/s]", caption=None):
    X, Y = np.meshgrid(np.asarray(x) * CM, np.asarray(y) * CM)
    m = ax.pcolormesh(X, Y, _masked(vz * CM, mask), shading="gouraud", cmap="jet", vmin=vmin, vmax=vmax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    fig.colorbar(m, ax=ax, label=label, shrink=0.85)
    if caption:
        ax.set_title(caption, fontsize=9)
    return m


def _vrange(*arrays):
    v = np.concatenate([np.ravel(a) for a in arrays if np.size(a)]) * CM
    if v.size == 0:
        return -1.0, 1.0
    lo, hi = np.percentile(v, [1, 99])
    return float(lo), float(hi if hi > lo else lo + 1e-6)


def plot_outlet_slice(out, *, particle_position, particle_velocity, particle_radius, x, y, velocity, mask,
                      chamber_width, grid_length, width, time=None, caption="", note=""):
    """Fig. 3.7: (a) particle slice at the plane coloured by v_z, (b) with the CG grid, the grid square of side l
    and the boundary (l/2 + Δ) of the particles that contribute, (c) the CG v_z of that snapshot."""
    fig = Figure(figsize=(15, 4.8))
    axs = fig.subplots(1, 3)
    vz = np.asarray(particle_velocity)[:, 2]
    vmin, vmax = _vrange(vz, np.asarray(velocity)[..., 2][np.asarray(mask, bool)])
    half = 0.5 * (chamber_width or grid_length + 2 * width) * CM
    for k, ax in enumerate(axs[:2]):
        patches = [Circle((p[0] * CM, p[1] * CM), r * CM) for p, r in zip(particle_position, particle_radius)]
        pc = PatchCollection(patches, cmap="jet", edgecolor="none")
        pc.set_array(vz * CM)
        pc.set_clim(vmin, vmax)
        ax.add_collection(pc)
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal")
        ax.set_xlabel("x [cm]")
        ax.set_ylabel("y [cm]")
        fig.colorbar(pc, ax=ax, label="$v_z$ [cm/s]", shrink=0.85)
        if k == 1:
            X, Y = np.meshgrid(np.asarray(x) * CM, np.asarray(y) * CM)
            ax.plot(X.ravel(), Y.ravel(), ".", color="k", ms=1.5)
            l = grid_length * CM
            ax.add_patch(Rectangle((-l / 2, -l / 2), l, l, fill=False, lw=2, ec="k"))
            e = l + 2 * width * CM
            ax.add_patch(Rectangle((-e / 2, -e / 2), e, e, fill=False, lw=1.2, ec="r"))
    axs[0].set_title("a) DEM slice" + (f", t = {time:.2f} s" if time is not None else ""), fontsize=9)
    axs[1].set_title("b) CG grid (black: side l; red: l/2 + Δ)", fontsize=9)
    _field_panel(fig, axs[2], x, y, np.asarray(velocity)[..., 2], mask, vmin, vmax, caption="c) CG field $v_z$")
    axs[2].set_xlim(-half, half)
    axs[2].set_ylim(-half, half)
    if caption:
        fig.suptitle(caption, fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


def plot_phase_vz(out, *, x, y, phase_times, velocity, mask, period, fractions=(0.0, 1 / 3, 2 / 3), caption="",
                  note=""):
    """Fig. 3.8: phase-averaged v_z at t* = 0, T_S/3, 2T_S/3 (nearest phase snapshot; its t* in the title): the
    harmonic fit's reconstruction, or the bins of eq. 3.11 (``cg.phase_method``)."""
    fig = Figure(figsize=(15, 4.6))
    axs = fig.subplots(1, len(fractions))
    pt = np.asarray(phase_times)
    ks = [int(np.argmin(np.abs(((pt - f * period) + period / 2) % period - period / 2))) for f in fractions]
    vz = np.asarray(velocity)[..., 2]
    vmin, vmax = _vrange(*[vz[k][np.asarray(mask)[k]] for k in ks])
    for ax, f, k in zip(np.atleast_1d(axs), fractions, ks):
        _field_panel(fig, ax, x, y, vz[k], np.asarray(mask)[k], vmin, vmax,
                     caption=f"t* = {pt[k]:.3f} s ≈ {f:.2f} T_S")
    if caption:
        fig.suptitle(caption, fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


def plot_cylindrical_profiles(out, *, z, v_r, v_phi, v_z, valid=None, planes=(), plane_names=("z0", "z1", "z2"),
                              band=0.003, caption="", note=""):
    """Fig. 3.9: time-averaged v_r, v_φ, v_z (eq. 3.12) against z, planes highlighted."""
    fig = Figure(figsize=(8, 4.8))
    ax = fig.subplots()
    z = np.asarray(z)
    ok = np.ones(z.size, bool) if valid is None else np.asarray(valid, bool)
    for v, lab, st in ((v_r, "$v_r$", "-"), (v_phi, r"$v_\phi$", "--"), (v_z, "$v_z$", "-.")):
        ax.plot(z[ok] * CM, np.asarray(v)[ok] * CM, st, label=lab)
    for zp, name, c in zip(planes, plane_names, PLANE_COLOURS):
        ax.axvspan((zp - band) * CM, (zp + band) * CM, color=c, alpha=0.3, label=name)
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set_xlabel("z [cm]")
    ax.set_ylabel("velocity [cm/s]")
    ax.legend(fontsize=8)
    ax.set_title(caption or "time-averaged cylindrical components", fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


def _harmonic_curve(coef, cov, t, omega, t_origin, dof):
    """The fitted periodic part at times t and the half-width of its pointwise 95 % band."""
    c = np.asarray(coef, float)
    K = (c.size - 1) // 2
    X = design_matrix(np.asarray(t, float), omega, K, t_origin)
    C = np.asarray(cov, float)[: c.size, : c.size]
    var = np.einsum("ti,ij,tj->t", X, C, X)
    return X @ c, stats.t.ppf(0.975, max(dof, 1)) * np.sqrt(np.maximum(var, 0.0))


def plot_plane_vx(out, *, times, velocity, planes_z, signal=None, plane_names=("z0", "z1", "z2"), caption="",
                  note=""):
    """Fig. 3.10: mean v_x(t) on the planes (velocity (nt, np, 3)) with, from ``signal`` (profiles.h5
    ``screw_signal``), the harmonic fit at the screw frequency and its 95 % band; the legend gives the first
    harmonic's amplitude with its interval, its p-value and whether it is resolved and stable across periods."""
    fig = Figure(figsize=(10, 4.8))
    ax = fig.subplots()
    t = np.asarray(times)
    lines = []
    for k, zp in enumerate(planes_z):
        col = PLANE_COLOURS[k % 3]
        name = plane_names[k] if k < len(plane_names) else "plane"
        lab = f"{name} = {zp * CM:.2f} cm"
        ax.plot(t, np.asarray(velocity)[:, k, 0] * CM, ".", ms=2, color=col, alpha=0.6)
        if signal is not None and "coef" in signal:
            a = signal["attrs"]
            coef, cov = signal["coef"][k, 0], signal["band_cov"][k, 0]
            fit, hw = _harmonic_curve(coef, cov, t, a["omega"], a["t_origin"], int(a["n_blocks"]) - 1)
            ax.fill_between(t, (fit - hw) * CM, (fit + hw) * CM, color=col, alpha=0.25, lw=0)
            ax.plot(t, fit * CM, "-", lw=1.4, color=col)
            amp = float(np.hypot(coef[1], coef[2]))
            pv = float(signal["p_value"][k, 0])
            verdict = "resolved" if pv < float(a["alpha"]) else "not resolved"
            stable = float(signal["stability_p"][k, 0]) >= 0.01
            lab += (f": $A_1$ = {amp * CM:.3f} ± {float(signal['amplitude_ci'][k, 0]) * CM:.3f} cm/s, p = {pv:.2g} "
                    f"({verdict}{'' if stable else ', changes between periods'})")
            if "phase_lag_xy" in signal:
                lines.append(f"{name}: φ(v_x) − φ(v_y) = {float(signal['phase_lag_xy'][k]):+.2f} ± "
                             f"{float(signal['phase_lag_xy_ci'][k]):.2f} rad")
        ax.plot([], [], ".-", color=col, label=lab)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$v_x$ [cm/s]")
    ax.legend(fontsize=7, loc="upper right")
    if lines:
        ax.text(0.01, 0.02, "\n".join(lines + ["(+π/2: v_y leads by a quarter period, the thesis' clockwise "
                                                 "screw)"]), transform=ax.transAxes, fontsize=7, va="bottom")
    title = "mean $v_x$ on the planes"
    if signal is not None and "coef" in signal:
        title += (f"; fit at the screw frequency ({int(signal['attrs']['order'])} harmonics) with its 95 % band "
                  f"(block jackknife)")
    ax.set_title(caption + "\n" + title if caption else title, fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


def plot_inlet_harmonic(out, *, x, y, harmonic, mask, component=2, caption="", note=""):
    """The first harmonic of the inlet velocity component (default v_z) at the screw frequency: a) amplitude,
    b) phase (the time of its maximum as a fraction of T_S), nodes where it is not resolved hatched (Benjamini–
    Hochberg at the fit's α), masked nodes blank."""
    h = harmonic
    a1, b1 = np.asarray(h.velocity)[1, ..., component], np.asarray(h.velocity)[2, ..., component]
    amp = np.hypot(a1, b1)
    frac = (np.arctan2(b1, a1) / (2 * np.pi)) % 1.0
    res = np.asarray(h.velocity_resolved)[..., component]
    valid = np.asarray(mask, bool)
    X, Y = np.meshgrid(np.asarray(x) * CM, np.asarray(y) * CM)
    fig = Figure(figsize=(12, 4.8))
    axs = fig.subplots(1, 2)
    name = "xyz"[component]
    m0 = axs[0].pcolormesh(X, Y, _masked(amp * CM, valid), shading="nearest", cmap="viridis")
    fig.colorbar(m0, ax=axs[0], label=f"$A_1(v_{name})$ [cm/s]", shrink=0.85)
    m1 = axs[1].pcolormesh(X, Y, _masked(frac, valid), shading="nearest", cmap="twilight", vmin=0, vmax=1)
    fig.colorbar(m1, ax=axs[1], label="time of the maximum [T_S]", shrink=0.85)
    unresolved = (valid & ~res).astype(float)
    for ax in axs:
        if unresolved.any():
            ax.contourf(X, Y, unresolved, levels=[0.5, 1.5], colors="none", hatches=["////"])
        ax.set_aspect("equal")
        ax.set_xlabel("x [cm]")
        ax.set_ylabel("y [cm]")
    n_valid = int(valid.sum())
    share = float(res[valid].mean()) if n_valid else 0.0
    axs[0].set_title(f"a) amplitude of the first harmonic of $v_{name}$", fontsize=9)
    axs[1].set_title(f"b) its phase; hatched: not resolved (resolved at {share:.0%} of {n_valid} nodes, "
                     f"FDR {h.alpha:g})", fontsize=9)
    if caption:
        fig.suptitle(caption, fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


def plot_inlet_transfer(out, fields, points, t=0.0, caption="", note=""):
    """Fig. 3.11: a) CG v_z at t* = t, b) the Keys transfer (eq. 3.14) of it onto ``points`` (m, 2) (FEM inlet
    nodes); points outside the CG grid are clamped to its edge."""
    it = InletInterpolator(fields, outside="clamp")
    pts = np.asarray(points, float)
    vz_nodes = it.velocity(pts, t)[:, 2]
    ok_nodes = it.mask(pts, t)
    k = int(np.argmin(np.abs(np.asarray(fields.phase_times) - t % fields.period)))
    vz = np.asarray(fields.velocity)[k, ..., 2]
    mk = np.asarray(fields.mask)[k]
    vmin, vmax = _vrange(vz[mk], vz_nodes[ok_nodes])
    fig = Figure(figsize=(11, 4.6))
    axs = fig.subplots(1, 2)
    _field_panel(fig, axs[0], fields.x, fields.y, vz, mk, vmin, vmax, caption=f"a) CG, t* = {t:.3f} s")
    sc = axs[1].scatter(pts[:, 0] * CM, pts[:, 1] * CM, c=vz_nodes * CM, s=12, cmap="jet", vmin=vmin, vmax=vmax)
    axs[1].scatter(pts[~ok_nodes, 0] * CM, pts[~ok_nodes, 1] * CM, s=5, c="0.4", marker="x", lw=0.5,
                   label="stencil touches masked CG nodes (v = 0 there)")
    axs[1].set_aspect("equal")
    axs[1].set_xlim(axs[0].get_xlim())
    axs[1].set_ylim(axs[0].get_ylim())
    axs[1].set_xlabel("x [cm]")
    axs[1].set_ylabel("y [cm]")
    axs[1].set_title(f"b) FEM inlet nodes ({len(pts)}), Keys bicubic", fontsize=9)
    if (~ok_nodes).any():
        axs[1].legend(fontsize=7, loc="lower right")
    fig.colorbar(sc, ax=axs[1], label="$v_z$ [cm/s]", shrink=0.85)
    if caption:
        fig.suptitle(caption, fontsize=9)
    fig.tight_layout()
    return save_png(fig, out, DPI, note)


# -- registry wrappers: draw(scene, root, out) ------------------------------------------------------------
def _caption(scene):
    return _figure_caption(scene)


def figure_note(scene, figure, root):
    return _note(scene, figure, root)


def _profiles(root):
    return read_profiles(Path(root) / "cg" / "profiles.h5")


def _inlet(root):
    return read_inlet_fields(Path(root) / "cg" / "inlet_fields.h5")


def fig3_7(scene, root, out):
    p = _profiles(root)
    s = p["snapshot"]
    a = s["attrs"]
    plot_outlet_slice(out, particle_position=s["particle_position"], particle_velocity=s["particle_velocity"],
                      particle_radius=s["particle_radius"], x=s["x"], y=s["y"], velocity=s["velocity"],
                      mask=s["mask"], chamber_width=float(a.get("chamber_width", 0.0)) or None,
                      grid_length=float(a["grid_length"]), width=float(p["attrs"]["width"]),
                      time=float(a["time"]), caption=_caption(scene),
                      note=figure_note(scene, "fig3_7", root))


def fig3_8(scene, root, out):
    f = _inlet(root)
    plot_phase_vz(out, x=f.x, y=f.y, phase_times=f.phase_times, velocity=f.velocity, mask=f.mask, period=f.period,
                  caption=_caption(scene), note=figure_note(scene, "fig3_8", root))


def fig3_9(scene, root, out):
    p = _profiles(root)
    c = p["cylindrical"]
    planes = p["planes"]["z"] if "planes" in p else ()
    plot_cylindrical_profiles(out, z=c["z"], v_r=c["v_r"], v_phi=c["v_phi"], v_z=c["v_z"], valid=c["valid"],
                              planes=planes, caption=_caption(scene),
                              note=figure_note(scene, "fig3_9", root))


def fig3_10(scene, root, out):
    p = _profiles(root)
    pl = p["planes"]
    plot_plane_vx(out, times=pl["times"], velocity=pl["velocity"], planes_z=pl["z"], signal=p.get("screw_signal"),
                  caption=_caption(scene), note=figure_note(scene, "fig3_10", root))


def inlet_harmonic(scene, root, out):
    f = _inlet(root)
    if f.harmonic is None:
        raise ValueError("inlet_fields.h5 holds the bin average (cg.phase_method: bins): no harmonic fit to map")
    plot_inlet_harmonic(out, x=f.x, y=f.y, harmonic=f.harmonic, mask=f.harmonic.velocity_nodes, caption=_caption(scene),
                        note=figure_note(scene, "inlet_harmonic", root))


def fem_inlet_nodes(x_extent, y_extent, nx=61, ny=20):
    """The thesis' FEM inlet node grid (61 × 20, ndgrid-like) over the given extents (m)."""
    X, Y = np.meshgrid(np.linspace(*x_extent, nx), np.linspace(*y_extent, ny))
    return np.c_[X.ravel(), Y.ravel()]


def fig3_11(scene, root, out):
    f = _inlet(root)
    try:
        xs = read_nip(Path(root) / "fem" / "nip.h5").x
        xe = (float(np.min(xs)), float(np.max(xs)))
    except (ContractError, FileNotFoundError, ValueError):  # no usable FEM output: the roll width
        w = float(scene.device.rolls.width)
        xe = (-w / 2, w / 2)
    pts = fem_inlet_nodes(xe, (float(f.y[0]), float(f.y[-1])))
    plot_inlet_transfer(out, f, pts, t=0.0, caption=_caption(scene), note=figure_note(scene, "fig3_11", root))
