"""Chapter-2 conveyor figures (thesis figs. 2.4-2.10, 2.14) from the sweep points of ``dem.scenes.conveyor``.

Pure matplotlib on an Agg canvas (no pyplot). Input: a list of point dicts (the ``point.json`` files of
``python -m dem.scenes.conveyor``; SI units); axes in the thesis' units: ε = y/R_C (eq. 2.1), throughput in
cm³/s, throughput/ω in cm³/rad, levels as y/R_C. ``python -m pipeline.figures.conveyor --out DIR POINT.json ...``
gathers the points into DIR/sweep.json (and the table DIR/sweep.md), writes the issue's checks (``dem.scenes.conveyor.sweep_checks``) into
DIR/checks.json and the figures into DIR/figures/.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pipeline.atomic import write_json, write_text

from .save import save_png

__all__ = ["plot_throughput", "plot_throughput_per_omega", "plot_levels", "plot_level_ratio", "plot_velocities",
           "plot_efficiency", "plot_throughput_friction", "plot_efficiency_friction", "make_figures", "main",
           "throughput_se", "table_markdown", "fig2_4", "fig2_5", "fig2_6", "fig2_7", "fig2_8", "fig2_9", "fig2_10", "fig2_14"]

CM3 = 1e6
DPI = 120
MARKERS = "osD^v<>ph*"
SHAFT_COLOURS = {0.0075: "tab:red", 0.0095: "black", 0.0115: "tab:blue"}


def _colour(rs):
    for k, c in SHAFT_COLOURS.items():
        if abs(k - rs) < 1e-9:
            return c
    return None


def _select(points, **eq):
    out = []
    for p in points:
        if all(abs(p[k] - v) < 1e-9 for k, v in eq.items()):
            out.append(p)
    return sorted(out, key=lambda p: p["epsilon"])


def _values(points, key):
    return sorted({round(p[key], 9) for p in points})


def _guides(ax, rho_S, colour="grey", shaft_top=True, shaft_bottom=False, axis=True, blade=None):
    if shaft_top:
        ax.axvline(rho_S, color=colour, lw=0.8)
    if shaft_bottom:
        ax.axvline(-rho_S, color=colour, lw=0.8)
    if axis:
        ax.axvline(0.0, color="grey", lw=0.8, ls="-.")
    if blade is not None:
        ax.axvline(blade, color=colour, lw=0.8, ls=":")


def _eps_axis(ax):
    ax.set_xlabel(r"fill level $\epsilon = y/R_C$ [-]")
    ax.set_xlim(-1.0, 1.0)


def _best_shaft(points, mu_pc=0.25, prefer=0.0095):
    """The shaft with the most (ε, ω) points at μ_PC (the thesis' 0.95 cm on a tie)."""
    n = {}
    for p in points:
        if abs(p["mu_pc"] - mu_pc) < 1e-9:
            n[round(p["R_S"], 9)] = n.get(round(p["R_S"], 9), 0) + 1
    return max(n, key=lambda rs: (n[rs], abs(rs - prefer) < 1e-9)) if n else prefer


def plot_throughput(points, out, *, R_S=None, mu_pc=0.25, caption=""):
    """Fig. 2.4: ⟨V̇⟩ against ε for every ω (one shaft: R_S, default the best-sampled one, 0.95 cm on a tie)."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    if R_S is None:
        R_S = _best_shaft(points, mu_pc)
    sel = _select(points, R_S=R_S, mu_pc=mu_pc)
    for k, w in enumerate(_values(sel, "omega_rpm")):
        q = _select(sel, omega_rpm=w)
        ax.plot([p["epsilon"] for p in q], [p["throughput"] * CM3 for p in q], marker=MARKERS[k % 10],
                label=f"{w:g} rpm")
    if sel:
        _guides(ax, sel[0]["rho_S"], "black")
    _eps_axis(ax)
    ax.set_ylabel(r"$\langle\dot V\rangle$ [cm$^3$/s]")
    ax.set_title(f"mean volume throughput, $R_S$ = {R_S * 100:g} cm, $\\mu_{{PC}}$ = {mu_pc:g}\n{caption}",
                 fontsize=9)
    ax.legend(fontsize=8)
    return save_png(fig, out, DPI)


def plot_throughput_per_omega(points, out, *, mu_pc=0.25, caption=""):
    """Fig. 2.5: ⟨V̇⟩/ω against ε, shafts in colours, speeds as markers (collapse = linearity in ω)."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    sel = _select(points, mu_pc=mu_pc)
    ws = _values(sel, "omega_rpm")
    for rs in _values(sel, "R_S"):
        c = _colour(rs)
        q_all = _select(sel, R_S=rs)
        for k, w in enumerate(ws):
            q = _select(q_all, omega_rpm=w)
            if not q:
                continue
            ax.plot([p["epsilon"] for p in q], [p["throughput_per_omega"] * CM3 for p in q], color=c,
                    marker=MARKERS[k % 10], lw=0.8, label=f"ρ_S = {rs / q_all[0]['R_C']:.2f}, {w:g} rpm")
        _guides(ax, q_all[0]["rho_S"], c, axis=False)
    ax.axvline(0.0, color="grey", lw=0.8, ls="-.")
    _eps_axis(ax)
    ax.set_ylabel(r"$\langle\dot V\rangle/\omega$ [cm$^3$/rad]")
    ax.set_title(f"throughput per screw speed (collapse over ω)\n{caption}", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    return save_png(fig, out, DPI)


def plot_levels(points, out, *, mu_pc=0.25, by="R_S", caption=""):
    """Fig. 2.6 (by shaft) / 2.11 (by friction): h_L (upper) and h_R (lower) against ε."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    sel = _select(points, mu_pc=mu_pc) if by == "R_S" else _select(points, R_S=0.0095)
    for j, v in enumerate(_values(sel, by)):
        q = _select(sel, **{by: v})
        c = _colour(v) if by == "R_S" else f"C{j}"
        lab = f"ρ_S = {q[0]['rho_S']:.2f}" if by == "R_S" else f"μ_PC = {v:g}"
        ax.scatter([p["epsilon"] for p in q], [p["h_L"] for p in q], color=c, marker="^", s=14, label=f"$h_L$, {lab}")
        ax.scatter([p["epsilon"] for p in q], [p["h_R"] for p in q], color=c, marker="v", s=14, label=f"$h_R$, {lab}")
        if by == "R_S":
            _guides(ax, q[0]["rho_S"], c, shaft_bottom=True, axis=False)
    ax.plot([-1, 1], [-1, 1], color="grey", lw=0.6, ls="--")
    _eps_axis(ax)
    ax.set_ylabel(r"particle level $h/R_C$ [-]")
    ax.set_title(f"left (lifting side) and right particle levels\n{caption}", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    return save_png(fig, out, DPI)


def plot_level_ratio(points, out, *, mu_pc=0.25, caption=""):
    """Fig. 2.7: h_R/h_L against ε for the shafts (points: speeds; dashed: mean over speeds)."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    sel = _select(points, mu_pc=mu_pc)
    for rs in _values(sel, "R_S"):
        q = _select(sel, R_S=rs)
        c = _colour(rs)
        ax.scatter([p["epsilon"] for p in q], [p["h_R"] / p["h_L"] for p in q], color=c, s=12)
        eps = sorted({p["epsilon"] for p in q})
        ax.plot(eps, [np.mean([p["h_R"] / p["h_L"] for p in q if p["epsilon"] == e]) for e in eps], color=c,
                ls="--", label=f"ρ_S = {q[0]['rho_S']:.2f}")
        _guides(ax, q[0]["rho_S"], c, shaft_bottom=True, axis=False)
    _eps_axis(ax)
    ax.set_ylabel(r"$h_R/h_L$ [-]")
    ax.set_title(f"level ratio\n{caption}", fontsize=9)
    ax.legend(fontsize=8)
    return save_png(fig, out, DPI)


def plot_velocities(points, out, *, mu_pc=0.25, by="R_S", caption=""):
    """Fig. 2.8 (by shaft) / 2.13 (by friction): (a) v̄_z/v_z^screw, (b) v̄_r/v_r^screw (eq. 2.3), (c) v̄_z/v̄_r."""
    fig = Figure(figsize=(13, 4.0))
    axs = [fig.add_subplot(1, 3, k + 1) for k in range(3)]
    sel = _select(points, mu_pc=mu_pc) if by == "R_S" else _select(points, R_S=0.0095)
    for j, v in enumerate(_values(sel, by)):
        q_all = _select(sel, **{by: v})
        c = _colour(v) if by == "R_S" else f"C{j}"
        lab = f"ρ_S = {q_all[0]['rho_S']:.2f}" if by == "R_S" else f"μ_PC = {v:g}"
        for k, w in enumerate(_values(q_all, "omega_rpm")):
            q = _select(q_all, omega_rpm=w)
            e = [p["epsilon"] for p in q]
            m = MARKERS[k % 10]
            kw = dict(color=c, marker=m, s=12, label=f"{lab}, {w:g} rpm")
            axs[0].scatter(e, [p["v_z_norm"] for p in q], **kw)
            axs[1].scatter(e, [p["v_r_norm"] for p in q], **kw)
            axs[2].scatter(e, [p["v_z"] / p["v_r"] for p in q], **kw)
        rho = q_all[0]["rho_S"]
        for ax in axs:
            ax.axvline(-rho, color=c, lw=0.8)
            ax.axvline((rho + 1) / 2, color=c, lw=0.8)
    for ax, lab in zip(axs, (r"$\bar v_z / v_z^{screw}$ [-]", r"$\bar v_r / v_r^{screw}$ [-]",
                             r"$\bar v_z / \bar v_r$ [-]")):
        ax.axvline(0.0, color="grey", lw=0.8, ls="--")
        _eps_axis(ax)
        ax.set_ylabel(lab)
    axs[0].set_title("a) axial", fontsize=9)
    axs[1].set_title("b) radial ||(v_x, v_y)||", fontsize=9)
    axs[2].set_title(f"c) ratio   {caption}", fontsize=9)
    axs[2].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    return save_png(fig, out, DPI)


def plot_efficiency(points, out, *, mu_pc=0.25, by="R_S", caption=""):
    """Fig. 2.9 (by shaft) / 2.14 (by friction): η (eq. 2.4, points) and η/0.63 (dashed, packing-rescaled)."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    sel = _select(points, mu_pc=mu_pc) if by == "R_S" else _select(points, R_S=0.0095)
    for j, v in enumerate(_values(sel, by)):
        q = _select(sel, **{by: v})
        c = _colour(v) if by == "R_S" else f"C{j}"
        lab = f"ρ_S = {q[0]['rho_S']:.2f}" if by == "R_S" else f"μ_PC = {v:g}"
        ax.scatter([p["epsilon"] for p in q], [p["eta"] for p in q], color=c, s=12, label=f"η, {lab}")
        eps = sorted({p["epsilon"] for p in q})
        ax.plot(eps, [np.mean([p["eta_packing"] for p in q if p["epsilon"] == e]) for e in eps], color=c,
                ls="--", label=f"η/φ (φ = {q[0]['packing_fraction']:g}), {lab}")
        rho = q[0]["rho_S"]
        ax.axvline(-rho, color=c, lw=0.8)
        ax.axvline((rho + 1) / 2, color=c, lw=0.8)
    ax.axvline(0.0, color="grey", lw=0.8, ls="--")
    _eps_axis(ax)
    ax.set_ylabel(r"conveying efficiency $\eta$ [-]")
    ax.set_title(f"efficiency (eqs. 2.4-2.5)\n{caption}", fontsize=9)
    ax.legend(fontsize=6)
    return save_png(fig, out, DPI)


def plot_throughput_friction(points, out, *, R_S=0.0095, caption=""):
    """Fig. 2.10: ⟨V̇⟩ against ε for every μ_PC (ρ_S = 0.49)."""
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    sel = _select(points, R_S=R_S)
    for k, mu in enumerate(_values(sel, "mu_pc")):
        q = _select(sel, mu_pc=mu)
        for j, w in enumerate(_values(q, "omega_rpm")):
            qq = _select(q, omega_rpm=w)
            ax.plot([p["epsilon"] for p in qq], [p["throughput"] * CM3 for p in qq], color=f"C{k}",
                    marker=MARKERS[j % 10], label=f"μ_PC = {mu:g}, {w:g} rpm")
    if sel:
        _guides(ax, sel[0]["rho_S"], "black")
    _eps_axis(ax)
    ax.set_ylabel(r"$\langle\dot V\rangle$ [cm$^3$/s]")
    ax.set_title(f"throughput for particle-conveyor frictions, $R_S$ = {R_S * 100:g} cm\n{caption}", fontsize=9)
    ax.legend(fontsize=6)
    return save_png(fig, out, DPI)


def plot_efficiency_friction(points, out, *, caption=""):
    """Fig. 2.14: η and η/0.63 against ε for every μ_PC."""
    return plot_efficiency(points, out, by="mu_pc", caption=caption)


def make_figures(points, outdir, caption="") -> list[Path]:
    """Every conveyor figure the sweep supports, named after the thesis figure (fig2_4.png, ...)."""
    outdir = Path(outdir)
    shafts = _values(points, "R_S")
    frictions = _values(_select(points, R_S=0.0095), "mu_pc")
    made = []
    if not points:
        return made
    made.append(plot_throughput(points, outdir / "fig2_4.png", caption=caption))
    made.append(plot_throughput_per_omega(points, outdir / "fig2_5.png", caption=caption))
    made.append(plot_levels(points, outdir / "fig2_6.png", caption=caption))
    made.append(plot_level_ratio(points, outdir / "fig2_7.png", caption=caption))
    made.append(plot_velocities(points, outdir / "fig2_8.png", caption=caption))
    made.append(plot_efficiency(points, outdir / "fig2_9.png", caption=caption))
    if len(frictions) > 1:
        made.append(plot_throughput_friction(points, outdir / "fig2_10.png", caption=caption))
        made.append(plot_efficiency_friction(points, outdir / "fig2_14.png", caption=caption))
    del shafts
    return made


def throughput_se(p) -> float:
    """Standard error (m^3/s) of ⟨V̇⟩ from the spread of the per-snapshot rates, taken as uncorrelated: std/√n with
    n = gather_time/snapshot_interval (an estimate; correlated samples make it larger)."""
    n = max(1, int(round(p["gather_time"] / p["snapshot_interval"])))
    return float(p["throughput_std"]) / math.sqrt(n)


def table_markdown(points) -> str:
    """The sweep as a Markdown table (thesis units: cm³/s, cm³/rad; levels in y/R_C; velocities by eq. 2.3),
    sorted by μ_PC, R_S, ω, ε."""
    head = ("| R_S [cm] (ρ_S) | μ_PC | ω [rpm] | ε | pitches | N | ⟨V̇⟩ [cm³/s] ± SE | ⟨V̇⟩/ω [cm³/rad] | η | "
            "η/0.63 | η_fill | h_L | h_R | v̄_z/v_z^s | v̄_r/v_r^s | wall [s] |")
    rows = [head, "|" + "---|" * (head.count("|") - 1)]
    key = lambda p: (p["mu_pc"], p["R_S"], p["omega_rpm"], p["n_pitches"], p["epsilon"])  # noqa: E731
    for p in sorted(points, key=key):
        rows.append(f"| {p['R_S'] * 100:.2f} ({p['rho_S']:.3f}) | {p['mu_pc']:g} | {p['omega_rpm']:g} | "
                    f"{p['epsilon']:.2f} | {p['n_pitches']} | {p['n_particles']} | {p['throughput'] * CM3:.3f} ± "
                    f"{throughput_se(p) * CM3:.3f} | {p['throughput_per_omega'] * CM3:.4f} | {p['eta']:.3f} | "
                    f"{p['eta_packing']:.3f} | {p['eta_fill']:.3f} | {p['h_L']:.3f} | {p['h_R']:.3f} | "
                    f"{p['v_z_norm']:.3f} | {p['v_r_norm']:.3f} | {p['wall_s']:.0f} |")
    return "\n".join(rows) + "\n"


# ---- registry entries (pipeline.figures.CONVEYOR_FIGURES): draw(scene, root, out), root = results/<scene>/
def _sweep_points(root, variant="quick"):
    path = Path(root) / "conveyor" / variant / "sweep.json"
    with open(path) as f:
        return json.load(f)


def _registry_caption(scene, pts):
    return f"scene {scene.name}, quick sweep ({len(pts)} points)"


def _registered(plot):
    def draw(scene, root, out):
        pts = _sweep_points(root)
        plot(pts, out, caption=_registry_caption(scene, pts))
    draw.__doc__ = plot.__doc__
    return draw


fig2_4 = _registered(plot_throughput)
fig2_5 = _registered(plot_throughput_per_omega)
fig2_6 = _registered(plot_levels)
fig2_7 = _registered(plot_level_ratio)
fig2_8 = _registered(plot_velocities)
fig2_9 = _registered(plot_efficiency)
fig2_10 = _registered(plot_throughput_friction)
fig2_14 = _registered(plot_efficiency_friction)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pipeline.figures.conveyor", description=__doc__)
    ap.add_argument("points", nargs="+", help="point.json files")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    from dem.scenes.conveyor import sweep_checks  # dem loads numba: only the sweep gatherer needs it, not the figures
    pts = []
    for p in a.points:
        with open(p) as f:
            pts.append(json.load(f))
    out = Path(a.out)
    write_json(out / "sweep.json", pts, indent=1, sort_keys=True)
    checks = sweep_checks(pts)
    write_json(out / "checks.json", checks, indent=1, sort_keys=True)
    write_text(out / "sweep.md", table_markdown(pts))
    fid = {p.get("scene", "") for p in pts}
    made = make_figures(pts, out / "figures", caption=f"{len(pts)} points, {', '.join(sorted(fid))}")
    print(json.dumps(dict(n_points=len(pts), figures=[str(m) for m in made],
                          collapse_max_spread=checks["collapse_max_spread"], minima={k: v["eps"] for k, v in
                                                                                     checks["minima"].items()},
                          minimum_shift=checks["minimum_shift"]), indent=1))
    if not all(math.isfinite(p["throughput"]) for p in pts):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
