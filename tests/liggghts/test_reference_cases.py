"""LIGGGHTS 3.8 itself against contact theory (Chung & Ooi tests 1-2, restitution, CDT rolling) and STL walls."""

import math

import numpy as np
import pytest

from dem.liggghts import cases
from dem.liggghts.deck import Deck
from dem.liggghts.runner import run_liggghts
from pipeline.contracts.liggghts_dump import iter_dumps

from liggghts_helpers import needs_liggghts, write_square_stl

pytestmark = [pytest.mark.liggghts, needs_liggghts]


@pytest.mark.parametrize("name", sorted(cases.CHUNG_OOI))
def test_chung_ooi_hertz(name, tmp_path):
    for c in cases.hertz_impact_case(name, tmp_path, steps_per_contact=1000):
        assert c["passed"], c


@pytest.mark.parametrize("e", [0.2, 0.5, 0.83, 0.98])
def test_restitution(e, tmp_path):
    c = cases.restitution_case(e, tmp_path)
    assert c["passed"], c


def test_soft_particles_below_5e6_run(tmp_path):
    c = cases.restitution_case(0.5, tmp_path, youngs=1e6)  # deck needs 'soft_particles yes'
    assert c["passed"], c


@pytest.mark.parametrize("model", ["cdt", "epsd2"])
def test_rolling_deceleration(model, tmp_path):
    c = cases.rolling_cdt_case(tmp_path, model=model)
    assert c["passed"], c


def test_no_rolling_friction_no_deceleration(tmp_path):
    c = cases.rolling_cdt_case(tmp_path, model="none")
    assert not c["passed"] and abs(c["measured"]) < 1e-3 * c["expected"]


def _drop_on(tmp_path, use_mesh, rotate=None, mu=0.0, steps=3000, v=(0.0, 0.0, -0.5), x0=(0.0, 0.0)):
    R = 1e-3
    tmp_path.mkdir(parents=True, exist_ok=True)
    d = Deck(box_lo=(-0.02, -0.02, -0.002), box_hi=(0.02, 0.02, 0.01), youngs=(1e7, 1e7), poisson=(0.3, 0.3),
             restitution=0.6, friction=mu, rolling="none", dt=2e-7, gravity=(0, 0, -9.81), skin=2e-4)
    d.add_particles([[x0[0], x0[1], R + 1e-5]], [R], 2500.0, velocities=[v])
    if use_mesh:
        d.add_mesh("plate", write_square_stl(tmp_path / "p.stl", 0.015, 0.0, n=3), 2, rotate=rotate)
    else:
        d.add_plane("z", 0.0, 2)
    d.add_dump(steps)
    d.run(steps)
    d.write(tmp_path)
    run_liggghts(tmp_path)
    return list(iter_dumps(tmp_path / "post" / "dump.*.txt"))[-1].columns


def test_stl_plane_equals_primitive_plane(tmp_path):
    a = _drop_on(tmp_path / "prim", False)
    b = _drop_on(tmp_path / "mesh", True)
    assert a["vz"][0] > 0.25  # rebounded (e = 0.6 of 0.5 m/s, minus gravity)
    np.testing.assert_allclose(b["z"], a["z"], rtol=1e-9)
    np.testing.assert_allclose(b["vz"], a["vz"], rtol=1e-7)


def test_rotating_mesh_drags_particle_in_rotation_sense(tmp_path):
    # plate turning about +z (right-hand rule) at 2 rad/s; a sphere resting at x = 5 mm is dragged towards +y
    T = 2 * math.pi / 2.0
    c = _drop_on(tmp_path, True, rotate=((0, 0, 0), (0, 0, 1), T), mu=0.5, steps=20000, v=(0, 0, 0), x0=(0.005, 0))
    assert c["vy"][0] > 0 and abs(c["vx"][0]) < c["vy"][0]


def test_wall_group_switched_off_and_rotation_changed(tmp_path):
    # a sphere rests on a turning "gate" plate 5 mm above the floor; the plate's rotation is changed, then stopped
    # and the gate group removed: the sphere must end on the floor (z = R to within the static overlap)
    R, h = 1e-3, 5e-3
    d = Deck(box_lo=(-0.02, -0.02, -0.002), box_hi=(0.02, 0.02, 0.02), youngs=(1e7, 1e7), poisson=(0.3, 0.3),
             restitution=0.3, friction=0.5, rolling="cdt", rolling_friction=0.1, dt=2e-6, gravity=(0, 0, -9.81),
             skin=2e-4)
    d.add_particles([[0.002, 0.0, h + R]], [R], 2500.0)
    d.add_plane("z", 0.0, 2)
    d.add_mesh("gate", write_square_stl(tmp_path / "g.stl", 0.01, h, n=2), 2, group="gate",
               rotate=((0, 0, 0), (0, 0, 1), 2.0))
    d.add_dump(2000)
    d.run(2000)
    d.set_rotation("gate", (0, 0, 0), (0, 0, -1), 1.0)
    d.run(2000)
    d.remove_wall_group("gate")
    d.run(30000)
    text = d.text()
    assert "unfix mv1_gate" in text and "unfix mv2_gate" in text and "unfix wg_gate" in text
    d.write(tmp_path)
    run_liggghts(tmp_path)
    frames = list(iter_dumps(tmp_path / "post" / "dump.*.txt"))
    z = [f.columns["z"][0] for f in frames]
    assert abs(z[1] - (h + R)) < 1e-5  # still on the gate after 2000 steps
    assert abs(z[-1] - R) < 1e-5  # on the floor at the end
