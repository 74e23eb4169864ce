"""A short run of the real engine on the chapter-2 conveyor (1 pitch): containment, periodic bookkeeping, the
direction of conveying and physical bounds. Not a physics result (far too short); see docs/conveyor.md."""
import math

import numpy as np
import pytest

from dem.scenes import conveyor as C
from pipeline.scene import load_scene


@pytest.fixture(scope="module")
def run(scenes_dir):
    scene = load_scene(scenes_dir / "conveyor_ch2.yaml")
    st = C.ConveyorSettings(n_pitches=1, settle_time=0.03, settle_rounds=1, transient_time=0.02, gather_time=0.1,
                            snapshot_interval=0.01, level_window=0.04, threads=1)
    bed = C.settle(scene, st)
    final = {}
    res = C.run_point(scene, st, bed, epsilon=-0.3, omega_rpm=48.0, final=final)
    return scene, st, bed, res, final


def test_settled_bed_is_contained(run):
    scene, st, bed, _, _ = run
    g = C.conveyor_geometry(scene, 1)
    rho = np.hypot(bed["position"][:, 0], bed["position"][:, 1])
    r = bed["radius"]
    assert bed["n"] > 500
    assert np.all(rho - r > g.R_S - 0.1 * r) and np.all(rho + r < g.R_C + 0.1 * r)   # overlap watch: 0.1 r
    # the engine wraps z into [0, L) at list rebuilds; in between a centre moves less than half the skin
    half_skin = 0.5 * scene.dem.skin * scene.particles.radius
    assert np.all((bed["position"][:, 2] >= -half_skin) & (bed["position"][:, 2] < g.L + half_skin))


def test_point_keeps_every_particle_inside(run):
    scene, st, bed, res, final = run
    g = C.conveyor_geometry(scene, 1)
    assert res["n_particles"] == len(final["ids"]) == np.count_nonzero(bed["position"][:, 1] <= -0.3 * g.R_C)
    x, r = final["position"], final["radius"]
    rho = np.hypot(x[:, 0], x[:, 1])
    assert np.all(rho - r > g.R_S - 0.1 * r) and np.all(rho + r < g.R_C + 0.1 * r)
    half_skin = 0.5 * scene.dem.skin * scene.particles.radius
    assert np.all((x[:, 2] >= -half_skin) & (x[:, 2] < g.L + half_skin))


def test_point_conveys_forward_within_physical_bounds(run):
    _, _, _, res, _ = run
    for k, v in res.items():
        if isinstance(v, float):
            assert math.isfinite(v), k
    # the flanks push along +z: the bed moves forward, but on average not faster than the screw's axial speed
    assert res["v_z"] > 0 and res["throughput_flux"] > 0
    assert 0 < res["eta_fill"] <= 1.0
    # plane-crossing mean vs volume flux: equal up to one partial crossing per particle over the gathering
    assert abs(res["throughput"] - res["throughput_flux"]) <= res["particle_volume"] / res["gather_time"]
    assert res["S"] == pytest.approx(C.occupied_area(-0.3, res["R_S"], res["R_C"]))
