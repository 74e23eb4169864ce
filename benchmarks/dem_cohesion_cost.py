"""Cost of the ``cohesion: elastoplastic`` effect, and proof that the cohesion-free kernel is unchanged.

Prints µs per particle-step of a small dense bed (spheres r = 1 mm ± 10 % on a cubic lattice of spacing 2 r in a
box, so both laws start from the same contact network, about half the lattice neighbours overlapping; no gravity;
CDT rolling; contacts per particle printed) for

* ``hertz`` in a process that never imports the elasto-plastic module (the engine as it is without cohesion),
* ``hertz`` in a process that has imported and registered it (must cost the same: the generated kernel text, and
  so the compiled code, is identical — its hash is printed),
* ``elastoplastic`` (thesis Table 4.1/4.5 MCC-like stiffnesses, scaled to r = 1 mm).

Each variant runs in its own process (compile, settle, then timed steps). Usage:
``.venv/bin/python benchmarks/dem_cohesion_cost.py [--n 3000] [--steps 2000] [--threads 1] [--repeat 3]``
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import subprocess
import sys
import time

import numpy as np


def _bed(normal: str, n: int, steps: int, threads: int, register: bool, settle: int, repeat: int = 3) -> dict:
    if register or normal == "elastoplastic":
        import dem.contact.normal_elastoplastic as ep  # noqa: F401,PLC0415
    from dem.contact import ContactModel  # noqa: PLC0415
    from dem.contact.compose import pair_header  # noqa: PLC0415
    from dem import DemSetup, Particles, Simulation  # noqa: PLC0415
    from dem.materials import Material, MaterialTable  # noqa: PLC0415
    from dem.walls import WallSet  # noqa: PLC0415

    r = 1.0e-3
    rng = np.random.default_rng(1)
    side = int(math.ceil(n ** (1 / 3)))
    a = 2.0 * r
    L = side * a
    g = (np.arange(side) + 0.5) * a
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])[:n]
    pos += rng.uniform(-0.02, 0.02, pos.shape) * r
    rad = r * (1 + 0.1 * (2 * rng.random(n) - 1))
    if normal == "elastoplastic":
        import dem.contact.normal_elastoplastic as ep  # noqa: PLC0415
        mt = ep.CohesiveMaterialTable()
    else:
        mt = MaterialTable()
    mt.add(Material("p", 1.0e7, 0.3, 1560.0))
    mt.add(Material("wall", 1.8e11, 0.3, 7800.0))
    for b in (0, 1):
        mt.set_pair(0, b, restitution=0.5, mu_slide=0.5, mu_roll=0.1)
    s = r / 3.125e-4                               # k ∝ r from the thesis' r_ref = 0.3125 mm
    kem = 5.0e3 * s
    if normal == "elastoplastic":
        mt.set_cohesion(0, 0, k_p=0.0492 * kem, k_e_max=kem, k_c=0.00957 * kem, phi=0.137)
        mt.set_cohesion(0, 1, k_p=0.0492 * kem, k_e_max=kem, k_c=0.0, phi=0.137)
    ws = WallSet()
    ws.add_box_faces((0, 0, 0), (L, L, L), material=1)
    m = 1560.0 * 4 / 3 * math.pi * (0.9 * r) ** 3
    dt = min(2e-6, 0.05 * math.pi * math.sqrt(m / 2 / kem))
    model = ContactModel(normal=normal, rolling="cdt")
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=Particles(pos, rad, 0), contact=model, walls=ws,
                              gravity=(0.0, 0.0, 0.0), threads=threads, progress=False, max_overlap=0.5,
                              dt_override=True))
    t0 = time.perf_counter()
    sim.run(settle * dt)                            # compile + warm up
    t1 = time.perf_counter()
    seg = []
    for _ in range(repeat):                         # the best of `repeat` segments (shared, noisy machines)
        a = time.perf_counter()
        sim.run(sim.t + steps * dt)
        seg.append(time.perf_counter() - a)
    from scipy.spatial import cKDTree  # noqa: PLC0415
    pairs = cKDTree(sim.position).query_pairs(2.2 * r, output_type="ndarray")
    d = np.linalg.norm(sim.position[pairs[:, 0]] - sim.position[pairs[:, 1]], axis=1)
    z = 2.0 * int(np.sum(d < sim.radius[pairs[:, 0]] + sim.radius[pairs[:, 1]])) / sim.n
    head = pair_header(model)
    return {"normal": normal, "registered": bool(register or normal == "elastoplastic"), "n": sim.n,
            "steps": steps, "threads": threads, "us_per_particle_step": 1e6 * min(seg) / (steps * sim.n),
            "us_per_particle_step_all": [1e6 * x / (steps * sim.n) for x in seg],
            "contacts_per_particle": z, "warmup_s": t1 - t0, "kernel_hash": hashlib.sha1(head.encode()).hexdigest()[:12]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--settle", type=int, default=200, help="warm-up steps before timing")
    ap.add_argument("--repeat", type=int, default=3, help="timed segments of --steps; the fastest is reported")
    ap.add_argument("--one", nargs=2, metavar=("NORMAL", "REGISTER"), help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(_bed(a.one[0], a.n, a.steps, a.threads, a.one[1] == "1", a.settle, a.repeat)))
        return
    rows = []
    for normal, reg in (("hertz", "0"), ("hertz", "1"), ("elastoplastic", "1")):
        out = subprocess.run([sys.executable, __file__, "--n", str(a.n), "--steps", str(a.steps), "--threads",
                              str(a.threads), "--settle", str(a.settle), "--repeat", str(a.repeat), "--one", normal, reg], capture_output=True, text=True, check=True)
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    print(f"{'variant':44s} {'N':>6s} {'contacts/p':>10s} {'us/particle-step':>17s} {'kernel hash':>13s}")
    for r_ in rows:
        name = f"{r_['normal']} (cohesion module {'imported' if r_['registered'] else 'not imported'})"
        print(f"{name:44s} {r_['n']:6d} {r_['contacts_per_particle']:10.2f} {r_['us_per_particle_step']:17.3f} "
              f"{r_['kernel_hash']:>13s}")
    h0, h1, ep_ = rows
    print(f"hertz kernel text identical with/without the cohesion module: {h0['kernel_hash'] == h1['kernel_hash']}")
    print(f"ratio hertz(imported)/hertz(not imported): {h1['us_per_particle_step'] / h0['us_per_particle_step']:.3f}")
    print(f"ratio elastoplastic/hertz: {ep_['us_per_particle_step'] / h0['us_per_particle_step']:.3f}")


if __name__ == "__main__":
    main()
