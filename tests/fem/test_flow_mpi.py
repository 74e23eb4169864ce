"""mpiexec -n 2 gives the same nip outputs as one rank (point values reduced over ranks, integrals all-reduced), and
a run checkpointed on one rank resumes on two (the state is stored by dof coordinates, fem/flow/checkpoint.py)."""
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

_SCRIPT = textwrap.dedent("""
    import h5py, sys, numpy as np
    from mpi4py import MPI
    from fem.feeds import periodic_inlet
    from fem.nip_run import run_settings
    from fem.scene_settings import FEMSettings, default_speed
    from fem.flow import FlowSettings
    from meshes.nip_mesh import NipGeometry, NipMeshParams
    geo = NipGeometry(z_in=0.19)
    st = FEMSettings(geometry=geo, mesh=NipMeshParams(n_z=6, n_y=2, n_x=3), flow=FlowSettings(dt=1.25 / 24),
                     t_end=float(sys.argv[2]) * 1.25 / 24, n_x_out=9, n_angle_out=11)
    m = run_settings(st, periodic_inlet(default_speed(st), 0.2, 1.25, geo.w_roll), outdir=sys.argv[1],
                     inlet_id=sys.argv[3] if len(sys.argv) > 3 else "")
    s = m["_series"]
    if MPI.COMM_WORLD.rank == 0:
        np.savez(sys.argv[1] + "/series.npz", **{k: v for k, v in s.items() if isinstance(v, np.ndarray)})
""")


@pytest.mark.mpi
@pytest.mark.slow
def test_two_ranks_match_one(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(_SCRIPT)
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    mpiexec = os.path.join(os.path.dirname(sys.executable), "mpiexec")
    def run(n, d, steps, *inlet_id):
        d.mkdir(exist_ok=True)
        subprocess.run([mpiexec, "-n", str(n), sys.executable, str(script), str(d), str(steps), *inlet_id],
                       check=True, env=env, capture_output=True, timeout=600)
        assert (d / "nip.h5").exists() and (d / "metrics.json").exists()
        return np.load(d / "series.npz")

    out = {n: run(n, tmp_path / f"n{n}", 3) for n in (1, 2)}
    # the first two steps on one rank, checkpointed; the third on two ranks, resumed
    run(1, tmp_path / "resumed", 2, "periodic-test")
    assert (tmp_path / "resumed" / "checkpoint.npz").exists()
    out["resumed"] = run(2, tmp_path / "resumed", 3, "periodic-test")
    assert len(out["resumed"]["times"]) == len(out[1]["times"]) == 3
    meta = json.loads((tmp_path / "resumed" / "metrics.json").read_text())
    assert meta["resumed_from_t_s"] == pytest.approx(2 * 1.25 / 24, rel=1e-9) and meta["mpi_ranks"] == 2
    for other in (2, "resumed"):
        for k in out[1].files:
            if k == "cpu_s":        # the march's CPU time: a timing, not a result
                continue
            a, b = out[1][k], out[other][k]
            scale = max(float(np.max(np.abs(a))), 1e-300)
            assert np.max(np.abs(a - b)) <= 1e-7 * scale, (other, k)    # Newton tolerance level (measured 8e-10)
