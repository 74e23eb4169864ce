"""Mesh study of the Johanson comparison (fem/verify.py, ``johanson_nip_angle`` and ``johanson_peak_pressure_ratio``).

The quick Johanson case (uniform inlet at Johanson's throughput, μ_seal = 0, Q1, one element layer across the width,
v_0 = 0.02 ω_R R, T_S/96, 3.25 s) on refined meshes n_z × n_y.  Prints per mesh: the FEM nip angle at slip fractions
2 / 5 / 10 % of the roll speed (the case uses 5 %), Johanson's α and α moved to the FEM's density at α, the peak
ratio, the FEM inlet pressure and the CPU time; writes each mesh's case parameters (JSON, with the centre-line slip,
density and pressure profiles) and a plot of the slip profiles.

    python benchmarks/fem_johanson_mesh.py --out results/benchmarks/johanson_mesh 24x8 36x12 48x16 56x19 64x21

Cost (1 thread): ~65 / 150 / 310 / 670 / 990 s CPU for the five meshes above.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx


def _mesh(text: str) -> tuple[int, int]:
    try:
        nz, ny = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"mesh {text!r}: expected NZxNY, e.g. 24x8") from None
    if nz < 2 or ny < 2:
        raise argparse.ArgumentTypeError(f"mesh {text!r}: n_z and n_y must be >= 2")
    return nz, ny


def run(meshes, out: Path) -> list[dict]:
    from fem import verify

    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for nz, ny in meshes:
        c0 = time.process_time()
        peak, nip = verify.case_johanson_peak_pressure_ratio(quick=True, mesh=(nz, ny))
        cpu = time.process_time() - c0
        p = nip["parameters"]
        (out / f"johanson_{nz}x{ny}.json").write_text(json.dumps({"peak": peak, "nip": nip, "cpu_s": cpu}))
        row = {"mesh": f"{nz}x{ny}", "cpu_s": cpu,
               **{f"nip_{k}_deg": math.degrees(v) for k, v in p["fem_nip_angle_at_slip_fraction_rad"].items()},
               "johanson_deg": math.degrees(nip["expected"]),
               "johanson_at_fem_density_deg": math.degrees(p["johanson_alpha_at_fem_density_at_alpha_rad"]),
               "rel_error": nip["rel_error"], "peak_ratio": peak["measured"],
               "fem_inlet_pressure_MPa": p["fem_inlet_pressure_Pa"] / 1e6, "profiles": p["fem_profiles_centre_line"]}
        rows.append(row)
        print(f"{row['mesh']:>6}: nip 2/5/10 % = {row['nip_0.02_deg']:.2f} / {row['nip_0.05_deg']:.2f} / "
              f"{row['nip_0.1_deg']:.2f} deg, Johanson {row['johanson_deg']:.2f} deg "
              f"({row['johanson_at_fem_density_deg']:.2f} at the FEM's density), rel. error {row['rel_error']:.3f}, "
              f"peak ratio {row['peak_ratio']:.2f}, FEM inlet {row['fem_inlet_pressure_MPa']:.1f} MPa, "
              f"{cpu:.0f} s CPU", flush=True)
    return rows


def plot(rows, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 4))
    for r in rows:
        pr = r["profiles"]
        ax.plot(np.degrees(pr["roll_angle_rad"]), 100 * np.asarray(pr["slip_over_roll_speed"]), label=r["mesh"])
    ax.axhline(-5, color="k", lw=0.8, ls="--", label="−5 % (nip angle)")
    if rows:
        ax.axvline(rows[0]["johanson_deg"], color="grey", lw=0.8, ls=":", label="Johanson α")
    ax.set_xlabel("roll angle θ from the gap [°]")
    ax.set_ylabel("slip (u − v_roll)·t / ω_R R [%]")
    ax.set_ylim(-30, 2)
    ax.set_title("Johanson case: period-mean centre-line slip on the rolls")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("meshes", nargs="*", type=_mesh, default=[(24, 8), (36, 12), (48, 16)], help="NZxNY")
    ap.add_argument("--out", type=Path, default=Path("results/benchmarks/johanson_mesh"))
    ap.add_argument("--plot-only", action="store_true", help="plot the JSON files already in --out")
    a = ap.parse_args(argv)
    if a.plot_only:
        rows = []
        for nz, ny in a.meshes:
            f = a.out / f"johanson_{nz}x{ny}.json"
            if not f.exists():
                ap.error(f"{f} not found: run the mesh first")
            d = json.loads(f.read_text())
            rows.append({"mesh": f"{nz}x{ny}", "johanson_deg": math.degrees(d["nip"]["expected"]),
                         "profiles": d["nip"]["parameters"]["fem_profiles_centre_line"]})
    else:
        rows = run(a.meshes, a.out)
    plot(rows, a.out / "johanson_slip_profiles.png")
    print(f"wrote {a.out / 'johanson_slip_profiles.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
