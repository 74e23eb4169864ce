"""DEM figures: fig. 3.3 (vertical section of a snapshot coloured by v_z), fig. 3.6 (Σ(V̇(z; t)) against time with
the gathering window), and the geometry sections of docs/geometry.md.

``fig3_3(scene, root, out)`` and ``fig3_6(scene, root, out)`` follow the registry signature of
:mod:`pipeline.figures` (``root`` = results/<scene>/). ``python -m pipeline.figures.dem geometry SCENE OUTDIR`` draws
``geometry_vertical.png``, ``geometry_horizontal.png`` and ``geometry_cross.png``. Matplotlib Agg; axes in cm.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from dem.scenes.b050h import b050h_geometry
from dem.scenes.monitors import sigma_series
from pipeline.contracts.particles import read_particles
from pipeline.contracts.throughput import PHASES, read_throughput
from pipeline.scene import load_scene

from .caveats import figure_note
from .save import save_png

__all__ = ["fig3_3", "fig3_6", "geometry_sections", "section_lines"]

CM = 100.0


def _plt():
    import matplotlib  # matplotlib: only where figures are drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # matplotlib, after use("Agg")

    return plt


def _caption(scene):
    return f"scene {scene.name} (fidelity: {scene.fidelity})"


# ------------------------------------------------------------------------------------------------ geometry outlines
def section_lines(g, which: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """Wall outlines of a section as (horizontal coords, vertical coords, style) in m.

    ``which``: 'vertical' (x = 0: z across, y up), 'horizontal' (y = 0: z across, x up), or 'cross_hopper' /
    'cross_inlet' (z = mid hopper / just past z1: x across, y up)."""
    L = []

    def seg(a, b, style="k"):
        L.append((np.array([a[0], b[0]]), np.array([a[1], b[1]]), style))

    def poly(xs, ys, style="k"):
        L.append((np.asarray(xs), np.asarray(ys), style))

    if which in ("vertical", "horizontal"):
        top = g.hopper_h if which == "vertical" else g.R_C
        seg((0, -g.R_C), (0, top))                                        # back wall
        seg((0, -g.R_C), (g.z1, -g.R_C))                                  # casing, lower side
        if which == "vertical":
            seg((g.hopper_z1, g.R_C), (g.z1, g.R_C))                      # casing top after the hopper
            seg((g.hopper_z1, g.R_C), (g.hopper_z1, g.hopper_h))          # hopper front
            if g.hopper_z0 > 0:
                seg((0, g.R_C), (g.hopper_z0, g.R_C))
                seg((g.hopper_z0, g.R_C), (g.hopper_z0, g.hopper_h))
        else:
            seg((0, g.R_C), (g.z1, g.R_C))
        for s in (1, -1):
            seg((0, s * g.R_S), (g.z1, s * g.R_S), "0.4")                 # shaft
        seg((g.z1, -g.R_S), (g.z1, g.R_S), "0.4")
        # flight cut by the section plane at φ = ±π/2 (vertical) or 0, π (horizontal), θ = 0
        phis = (0.5 * math.pi, 1.5 * math.pi) if which == "vertical" else (0.0, math.pi)
        for phi, sgn in zip(phis, (1, -1)):
            nk = int(g.z1 / g.pitch) + 3
            for k in range(-nk, nk + 1):
                zc = g.t_flight / 2 + g.lam * (phi + 2 * math.pi * k)     # centre helix at ψ = φ + 2πk
                if g.t_flight / 2 - 1e-12 <= zc <= g.z1 - g.t_flight / 2 + 1e-12:
                    z0, z1 = zc - g.t_flight / 2, zc + g.t_flight / 2
                    poly([z0, z1, z1, z0, z0], sgn * np.array([g.R_S, g.R_S, g.R_B, g.R_B, g.R_S]), "tab:blue")
        if which == "vertical":
            for s in (1, -1):
                seg((g.z1, s * g.R_C), (g.z1, s * g.w / 2))               # chamber back wall
                seg((g.z1, s * g.w / 2), (g.z_meet, s * g.w / 2))         # chamber top / bottom
                th = np.linspace(0, 2 * math.pi, 200)
                poly(g.z4 + g.R * np.cos(th), s * g.y_roll + g.R * np.sin(th), "tab:red")
            seg((g.z4, -g.gap / 2), (g.z4, g.gap / 2), "tab:green--")     # gate (loading only)
        else:
            for s in (1, -1):
                seg((g.z1, s * g.R_C), (g.z1, s * g.w / 2))
                seg((g.z1, s * g.w / 2), (g.z_taper_end, s * g.w_R / 2))  # taper
                seg((g.z_taper_end, s * g.w_R / 2), (g.z_end, s * g.w_R / 2), "tab:purple")   # cheek plates
        return L
    # cross-sections (x across, y up)
    th = np.linspace(0, 2 * math.pi, 300)
    if which == "cross_hopper":
        pa, pb = g.window_angles
        ph = np.linspace(pb, pa + 2 * math.pi, 300)
        poly(g.R_C * np.cos(ph), g.R_C * np.sin(ph))
        yb = g.hopper_y_bottom
        for s in (1, -1):
            seg((s * g.hopper_w / 2, yb), (s * g.hopper_w / 2, g.hopper_h))
        poly(g.R_S * np.cos(th), g.R_S * np.sin(th), "0.4")
        poly(g.R_B * np.cos(th), g.R_B * np.sin(th), "tab:blue:")
        return L
    if which == "cross_inlet":
        h = g.w / 2
        poly([-h, h, h, -h, -h], [-h, -h, h, h, -h])
        poly(g.R_C * np.cos(th), g.R_C * np.sin(th), "0.5")
        poly(g.R_S * np.cos(th), g.R_S * np.sin(th), "0.4")
        for s in (1, -1):
            seg((s * g.w_R / 2, -h), (s * g.w_R / 2, h), "tab:purple--")
        return L
    raise ValueError(f"section {which!r}: allowed vertical, horizontal, cross_hopper, cross_inlet")


def _draw_lines(ax, lines, scale=CM):
    for xs, ys, style in lines:
        ls = "-"
        for suffix, kind in (("--", "--"), (":", ":")):
            if style.endswith(suffix):
                style, ls = style[:-len(suffix)], kind
        ax.plot(xs * scale, ys * scale, color=style or "k", ls=ls, lw=1.0)


def geometry_sections(scene, outdir) -> list[Path]:
    """Draw the press sections into ``outdir`` (PNG); returns the paths."""
    plt = _plt()
    g = b050h_geometry(scene)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    made = []
    for which, title, ylab in (("vertical", "vertical section x = 0", "y (cm)"),
                               ("horizontal", "horizontal section y = 0", "x (cm)")):
        fig, ax = plt.subplots(figsize=(9, 3.6), dpi=110)
        _draw_lines(ax, section_lines(g, which))
        lo, hi = (-g.w / 2, g.hopper_h) if which == "vertical" else (-g.w / 2, g.w / 2)
        for name, z in zip(("z0", "z1", "z2", "z3", "z4"), g.planes):
            ax.axvline(z * CM, color="0.6", lw=0.6, ls=":")
            ax.text(z * CM, hi * CM * 1.02, name, ha="center", va="bottom", fontsize=8)
        ax.axvline(g.z_out * CM, color="tab:orange", lw=0.8, ls="-.")
        ax.text(g.z_out * CM, lo * CM, " outlet", color="tab:orange", fontsize=8, va="bottom")
        if which == "vertical":
            ax.text(0.5 * (g.hopper_z0 + g.hopper_z1) * CM, g.hopper_h * CM * 0.9, "hopper", ha="center",
                    fontsize=8)
        ax.set_xlim(-0.5, (g.z_end + 0.01) * CM)
        ax.set_ylim(lo * CM * 1.1, hi * CM * 1.12)
        ax.set_aspect("equal")
        ax.set_xlabel("z (cm), flow direction")
        ax.set_ylabel(ylab)
        ax.set_title(f"B050H {title} - {_caption(scene)}", fontsize=9)
        fig.tight_layout()
        p = outdir / f"geometry_{which}.png"
        save_png(fig, p)
        plt.close(fig)
        made.append(p)
    fig, axs = plt.subplots(1, 2, figsize=(8, 4), dpi=110)
    for ax, which, title in ((axs[0], "cross_hopper", "z in the hopper: casing window, shaft, blade radius"),
                             (axs[1], "cross_inlet", "z just past z1: chamber, casing mouth, cheek plates")):
        _draw_lines(ax, section_lines(g, which))
        if which == "cross_inlet":
            l = scene.cg.grid.size / 2
            cx, cy = scene.cg.grid.center_x, scene.cg.grid.center_y
            ax.plot((cx + np.array([-l, l, l, -l, -l])) * CM, (cy + np.array([-l, -l, l, l, -l])) * CM, "k--",
                    lw=0.7, label="CG grid")
            ax.legend(fontsize=7, loc="lower right")
        ax.set_aspect("equal")
        ax.set_xlabel("x (cm)")
        ax.set_ylabel("y (cm)")
        ax.set_title(title, fontsize=8)
    fig.suptitle(f"B050H cross-sections, seen with the flow towards the viewer - {_caption(scene)}", fontsize=9)
    fig.tight_layout()
    p = outdir / "geometry_cross.png"
    save_png(fig, p)
    plt.close(fig)
    made.append(p)
    return made


# ------------------------------------------------------------------------------------------------ fig. 3.3
def fig3_3(scene, root, out) -> None:
    """Vertical section |x| < 1.5 r_max of the last full snapshot (in the gathering window if there is one),
    particles coloured by v_z (cm/s), with the wall outlines."""
    plt = _plt()
    root = Path(root)
    g = b050h_geometry(scene)
    with read_particles(root / "dem" / "particles.h5") as pf:
        if "full" not in pf.groups or len(pf.groups["full"]) == 0:
            raise FileNotFoundError("particles.h5 has no full snapshots")
        grp = pf.groups["full"]
        i = len(grp) - 1
        tp = root / "dem" / "throughput.h5"
        if tp.exists():
            th = read_throughput(tp)
            if "phase" in th and np.any(th["phase"] == 3):
                t_g = th["times"][th["phase"] == 3]
                inside = np.flatnonzero((grp.times >= t_g[0]) & (grp.times <= t_g[-1]))
                if inside.size:
                    i = int(inside[-1])
        t = float(grp.times[i])
        s = grp.snapshot(i)
    x, v, r = s["position"], s["velocity"], s["radius"]
    sel = np.abs(x[:, 0]) < 1.5 * scene.particles.r_max
    fig, ax = plt.subplots(figsize=(9, 3.8), dpi=120)
    vz = v[sel, 2] * CM
    lim = max(np.percentile(np.abs(vz), 98) if vz.size else 1.0, 1e-3)
    # marker area in points²: the particle's section radius at the cut, to scale on the axes
    sc = ax.scatter(x[sel, 2] * CM, x[sel, 1] * CM, c=vz, s=(r[sel] / scene.particles.radius) ** 2 * 9,
                    cmap="coolwarm", vmin=-lim, vmax=lim, linewidths=0)
    _draw_lines(ax, section_lines(g, "vertical"))
    fig.colorbar(sc, ax=ax, label="v_z (cm/s)", shrink=0.85)
    ax.set_aspect("equal")
    ax.set_xlim(-0.5, (g.z_end + 0.005) * CM)
    ax.set_ylim(-g.w / 2 * CM * 1.1, g.hopper_h * CM * 1.05)
    ax.set_xlabel("z (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_title(f"Fig. 3.3: vertical section |x| < 1.5 r_max at t = {t:.2f} s, coloured by v_z - "
                 f"{_caption(scene)}", fontsize=9)
    fig.tight_layout()
    save_png(fig, out, note=figure_note(scene, "fig3_3", root, width=130))
    plt.close(fig)


# ------------------------------------------------------------------------------------------------ fig. 3.6
def fig3_6(scene, root, out) -> None:
    """Σ(V̇(z; t)) (eq. 3.9) at every plane against time: V̇ averaged over one screw period, V̇_steady its mean over
    the gathering window (red); phase boundaries dotted."""
    plt = _plt()
    d = read_throughput(Path(root) / "dem" / "throughput.h5")
    t, rate = d["times"], d["volume_rate"]
    ph = d.get("phase", np.zeros(len(t), np.int8))
    T = scene.device.screw.period
    gat = ph == 3
    t_ref = t[gat][0] - 1e-12 if gat.any() else (t[-1] - T if len(t) else 0.0)
    sig = sigma_series(t, rate, T, t_ref)
    names = d.get("plane_names") or [f"z{j}" for j in range(rate.shape[1])]
    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=120)
    for j in range(rate.shape[1]):
        ok = t >= (t[0] + T)
        ax.plot(t[ok], sig[ok, j], lw=1.0, label=f"{names[j]} = {d['plane_z'][j] * CM:.2f} cm")
    if gat.any():
        ax.axvspan(t[gat][0], t[gat][-1], color="red", alpha=0.15, label="data gathering")
    for k in range(1, len(ph)):
        if ph[k] != ph[k - 1]:
            ax.axvline(t[k], color="0.4", ls=":", lw=0.8)
            ax.text(t[k], 0.97, " " + PHASES.get(int(ph[k]), "?"), transform=ax.get_xaxis_transform(), fontsize=7,
                    ha="left", va="top")
    thr = scene.dem.steady.threshold
    ax.axhline(thr, color="k", lw=0.6, ls="--", label=f"threshold {thr:g}")
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 10)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("Σ(V̇(z;t)) (-)")
    ax.legend(fontsize=7, ncol=2, loc="lower left")
    ax.set_title(f"Fig. 3.6: relative deviation of the throughput (one-period mean) - {_caption(scene)}",
                 fontsize=9)
    fig.tight_layout()
    save_png(fig, out, note=figure_note(scene, "fig3_6", root, width=100))
    plt.close(fig)


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) != 3 or argv[0] != "geometry":
        print("usage: python -m pipeline.figures.dem geometry SCENE OUTDIR", file=sys.stderr)
        return 2
    for p in geometry_sections(load_scene(argv[1]), argv[2]):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
