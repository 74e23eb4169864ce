"""One log-log plot per stage of the study table: error against CPU time, one series per knob and output."""
from __future__ import annotations

from pathlib import Path

from .ladders import STAGES
from .table import _cost, _read_csv

__all__ = ["plot_study"]

def plot_study(csv_path: Path, outdir: Path, scene) -> list[Path]:
    """One log-log plot per stage: error against wall time, one series per knob and output, presets marked."""
    import matplotlib  # matplotlib: optional for the study's runs, loaded to draw

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # matplotlib: after use("Agg")
    from matplotlib.lines import Line2D  # matplotlib

    from pipeline.figures.save import save_png  # matplotlib, on import

    rows = [r for r in _read_csv(csv_path) if r["error"] not in ("", "nan")]
    paths = []
    for stage in STAGES:
        sr = [r for r in rows if r["stage"] == stage and not r["status"].startswith("reference")
              and r["knob"] != "noise floor"]
        if not sr:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        floors = {r["output"]: float(r["noise_floor"]) for r in sr if r.get("noise_floor") not in ("", None)}
        for k, (q, fl) in enumerate(sorted(floors.items())):
            ax.axhline(max(fl, 1e-6), color=f"C{k}", ls=":", lw=1)
            ax.annotate(f"noise floor {q}", (0.01, max(fl, 1e-6)), xycoords=("axes fraction", "data"), fontsize=6,
                        color=f"C{k}", va="bottom")
        knobs = sorted({r["knob"] for r in sr})
        outputs = sorted({r["output"] for r in sr})
        for key in sorted({(r["knob"], r["output"]) for r in sr}):
            pts = [r for r in sr if (r["knob"], r["output"]) == key]
            t = [_cost(r) for r in pts]
            e = [max(float(r["error"]), 1e-6) for r in pts]
            # colour: the output; marker and line: the knob
            k = knobs.index(key[0])
            ax.plot(t, e, marker="osD^vP*X"[k % 8], ls=("-", "--", "-.", ":")[k % 4],
                    color=f"C{outputs.index(key[1]) % 10}", label=f"{key[0]}: {key[1]}")
            for r, ti, ei in zip(pts, t, e):
                ax.annotate(r["rung"], (ti, ei), fontsize=6, xytext=(3, 3), textcoords="offset points")
                if r["preset"]:
                    ax.plot(ti, ei, "k*", ms=12, mfc="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(("CPU time of the whole pipeline" if stage == "pipeline" else "CPU time of the rung")
                      + " [s] (= wall time on one idle core)")
        ax.set_ylabel("error against the finest rung [-]\n(relative; phase_lag: in screw periods)"
                      if any(r["output"] == "phase_lag" for r in sr) else "relative error against the finest rung [-]")
        ax.set_title(f"{stage}: accuracy against cost ({scene.name}, {scene.fidelity}); ☆ preset"
                     + ("; dotted: noise floor" if floors else ""), fontsize=9)
        # two short legends outside the axes (they covered the points): colour = output, marker and line = knob
        by_output = [Line2D([], [], color=f"C{i % 10}", lw=2, label=o) for i, o in enumerate(outputs)]
        by_knob = [Line2D([], [], color="0.3", marker="osD^vP*X"[i % 8], ls=("-", "--", "-.", ":")[i % 4],
                          label=kn) for i, kn in enumerate(knobs)]
        first = ax.legend(handles=by_output, title="output (colour)", fontsize=7, title_fontsize=7,
                          loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.add_artist(first)
        ax.legend(handles=by_knob, title="knob (marker, line)", fontsize=7, title_fontsize=7, loc="lower left",
                  bbox_to_anchor=(1.01, 0.0))
        ax.grid(True, which="both", alpha=0.3)
        p = outdir / f"accuracy_cost_{stage}.png"
        save_png(fig, p, 120, tight=True)
        plt.close(fig)
        paths.append(p)
    return paths
