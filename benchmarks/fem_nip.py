"""Benchmark of the FEM nip flow: wall time per screw period for three mesh sizes on 1 and 2 MPI ranks (velocity
Q1, the scene default), optionally Q2 and GAMG.  Prints a table; asserts nothing.

    .venv/bin/python benchmarks/fem_nip.py [--steps N] [--quick] [--refines 1,2,4] [--extra]

Each configuration: short domain (last 2 cm before the gap), uniform inlet; the first solve (continuation) is timed
separately, then N steps of dt = T_S/24; time per period = (march time / N) × 24.  Besides the wall time the march's
process CPU time (user + system, summed over the ranks) per period is printed, and the 1-minute load average before
each configuration: on a shared machine the wall time is inflated by the other processes, the CPU time much less.
The 2-rank runs re-launch this script under ``mpiexec -n 2``.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import h5py  # noqa: F401  -- before dolfinx

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))


def one(refine: float, degree: int, solver: str, steps: int) -> dict:
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from fem.dpc import load_table
    from fem.flow import FlowSettings, NipFlow
    from fem.feeds import uniform_inlet
    from fem.scene_settings import FEMSettings, default_speed
    from meshes.nip_mesh import NipGeometry, NipMeshParams, build_nip_mesh

    geo = NipGeometry(z_in=0.19)
    mp = NipMeshParams(n_z=6, n_y=2, n_x=3, refine=refine)
    flow = FlowSettings(dt=1.25 / 24, velocity_degree=degree, linear_solver=solver)
    st = FEMSettings(geometry=geo, mesh=mp, flow=flow)
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    mesh, ft = build_nip_mesh(geo, mp, comm)
    fl = NipFlow(mesh, ft, geo, st.flow, load_table(), uniform_inlet(default_speed(st)))
    t1 = time.perf_counter()
    fl.initialise()
    t2 = time.perf_counter()
    c2 = _cpu()
    its = 0
    for _ in range(steps):
        its += fl.step().newton_its
    t3 = time.perf_counter()
    cpu = comm.allreduce(_cpu() - c2)
    return {"refine": refine, "degree": degree, "solver": solver, "ranks": comm.size,
            "cells": mesh.topology.index_map(3).size_global, "dofs": fl.V.dofmap.index_map.size_global * 3,
            "setup_s": t1 - t0, "first_solve_s": t2 - t1, "per_period_s": (t3 - t2) / steps * 24,
            "newton_per_step": its / steps, "cpu_per_period_s": cpu / steps * 24}


def _cpu() -> float:
    import resource
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--quick", action="store_true", help="only the smallest mesh")
    ap.add_argument("--refines", default="1,2,4", help="comma-separated mesh refinements (all counts scaled)")
    ap.add_argument("--extra", action="store_true", help="also Q2 (MUMPS) and Q2 with GAMG at refine 1")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        r, d, s = a.child.split(",")
        res = one(float(r), int(d), s, a.steps)
        from mpi4py import MPI
        if MPI.COMM_WORLD.rank == 0:
            print("RESULT " + json.dumps(res), flush=True)
        return
    configs = []
    refines = (1.0,) if a.quick else tuple(float(r) for r in a.refines.split(","))
    for r in refines:
        for n in (1, 2):
            configs.append((r, 1, "mumps", n))
    if a.extra:
        configs += [(1.0, 2, "mumps", 1), (1.0, 2, "mumps", 2), (1.0, 2, "gamg", 1)]
    print(f"{'refine':>6} {'deg':>3} {'solver':>6} {'ranks':>5} {'cells':>6} {'dofs':>7} {'first s':>8} "
          f"{'s/period':>9} {'cpu s/period':>12} {'newton/step':>11} {'load':>5}")
    for r, d, s, n in configs:
        cmd = [sys.executable, __file__, "--steps", str(a.steps), "--child", f"{r},{d},{s}"]
        if n > 1:
            mpiexec = os.path.join(os.path.dirname(sys.executable), "mpiexec")
            cmd = [mpiexec, "-n", str(n)] + cmd
        load = os.getloadavg()[0]
        out = subprocess.run(cmd, capture_output=True, text=True)
        line = [x for x in out.stdout.splitlines() if x.startswith("RESULT ")]
        if not line:
            print(f"{r:>6} {d:>3} {s:>6} {n:>5}  failed: {(out.stderr or out.stdout).strip().splitlines()[-1:]}")
            continue
        q = json.loads(line[0][7:])
        print(f"{q['refine']:>6} {q['degree']:>3} {q['solver']:>6} {q['ranks']:>5} {q['cells']:>6} {q['dofs']:>7} "
              f"{q['first_solve_s']:>8.2f} {q['per_period_s']:>9.2f} {q['cpu_per_period_s']:>12.2f} "
              f"{q['newton_per_step']:>11.1f} {load:>5.1f}", flush=True)


if __name__ == "__main__":
    main()
