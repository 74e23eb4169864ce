"""LIGGGHTS 3.8 reference numbers: contact-theory cases and the dense-bed cost per particle-step.

Usage: python benchmarks/liggghts_reference.py [--cases] [--bed N ...] [--np 1 2] [--n-time 2000] [--keep DIR]
Writes every deck it runs under DIR (default: a temporary directory) and prints a table; --json FILE saves it.
Needs `liggghts` on PATH (apt-get install liggghts).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dem.liggghts.cases import run_reference_cases  # noqa: E402
from dem.liggghts.dense_bed import run_dense_bed  # noqa: E402
from dem.liggghts.runner import find_liggghts  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", action="store_true", help="run the contact-theory cases")
    ap.add_argument("--bed", type=int, nargs="*", default=[], help="dense-bed sizes, e.g. 20000 80000")
    ap.add_argument("--np", type=int, nargs="*", default=[1, 2], help="MPI ranks for the bed")
    ap.add_argument("--n-time", type=int, default=2000, help="timed steps after settling")
    ap.add_argument("--n-settle", type=int, default=None, help="settling steps (default: dense_bed's rule)")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--youngs", type=float, default=None, help="particle Young's modulus (default Table 3.2, 1e10)")
    ap.add_argument("--settle-nice", type=int, default=0, help="nice level of the (untimed) settling run")
    ap.add_argument("--keep", type=Path, default=None, help="directory for decks and logs (kept)")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    exe = find_liggghts()
    root = a.keep or Path(tempfile.mkdtemp(prefix="liggghts_ref_"))
    head = subprocess.run([exe, "-h"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"# {head.strip()}  binary {os.path.realpath(exe)}  host {platform.node()} ({os.cpu_count()} cpus)")
    print(f"# decks and logs under {root}")
    result = {"liggghts": head.strip(), "binary": os.path.realpath(exe), "cases": [], "bed": []}
    if a.cases:
        print(f"{'case':40s} {'quantity':13s} {'expected':>13s} {'LIGGGHTS':>13s} {'rel.err':>9s}")
        for c in run_reference_cases(root / "cases"):
            result["cases"].append(c)
            print(f"{c['name']:40s} {c['quantity']:13s} {c['expected']:13.6g} {c['measured']:13.6g} "
                  f"{c['rel_error']:9.2e}{'' if c['passed'] else '  FAIL'}")
    for n in a.bed:
        for np_ in a.np:
            kw = {"n_time": a.n_time}
            if a.n_settle is not None:
                kw["n_settle"] = a.n_settle
            if a.youngs is not None:
                kw["youngs_particle"] = a.youngs
            r = run_dense_bed(n, a.seed, root / f"bed{n}", np=np_, settle_nice=a.settle_nice, **kw)
            r["load_avg"] = os.getloadavg()[0]
            result["bed"].append(r)
            print(f"dense bed n={n} np={np_}: {r['us_per_particle_step']:.4f} us/particle-step over "
                  f"{r['time_steps']} steps, CPU {r['cpu_us_per_particle_step']:.4f} (settling {r['settle_steps']} steps: "
                  f"{r['settle_us_per_particle_step']:.4f}), Y_P={r['youngs_particle']:.3g} Pa, dt={r['dt']:.3g} s, "
                  f"load avg {r['load_avg']:.2f}", flush=True)
    if a.json:
        a.json.write_text(json.dumps(result, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
