"""The wall candidate list of a rebuild (coarse-cell pre-test + exact test) is exactly the brute-force set
{(i, w): w_distance(p_i) < r_i + skin} over every particle and wall, in the tiny device with turning screw and rolls."""
import importlib

import numpy as np
from numba import njit

from dem.engine import Simulation
from dem.scenes.phases import B050HRun
from pipeline.scene import load_scene

from tests.conftest import ROOT


def _brute(wd):
    @njit
    def brute(W, nw, t, x, r, skin):
        out = np.zeros((x.shape[0], nw), np.bool_)
        for i in range(x.shape[0]):
            for w in range(nw):
                out[i, w] = wd(W, w, t, x[i, 0], x[i, 1], x[i, 2]) < r[i] + skin
        return out
    return brute


def test_wall_candidates_equal_brute_force(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    run = B050HRun(scene, tmp_path, progress=False, log=lambda m: None)
    run.walls.set_loading(0.0, scene.dem.loading.screw_speed_fraction)
    x, r = run._initial()
    run.walls.set_operational(0.05)
    rng = np.random.default_rng(3)
    x = x + rng.normal(scale=0.3 * r[:, None], size=x.shape)      # off the lattice, some near or in the walls
    sim = Simulation(run._setup(x, r))
    brute = _brute(importlib.import_module(sim.wall_module).wall_distance)
    for t in (0.0, 0.137, 0.402):                                   # screw and rolls at several angles
        sim.t = t
        sim._rebuild(sim.ids)
        want = brute(sim.wdata, sim.nw, t, sim.position, sim.radius, sim.skin)
        got = np.zeros_like(want)
        got[np.repeat(np.arange(sim.n), np.diff(sim.WC[0])), sim.WC[1]] = True
        assert want.sum() > 0.05 * sim.n
        assert np.array_equal(got, want)
