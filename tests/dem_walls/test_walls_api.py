"""API-level checks of dem.walls: plane contact, motion (θ schedule, surface velocity), on/off, input errors."""
import math

import numpy as np
import pytest

from dem.walls import (WallInputError, WallSet, set_active, set_omega, set_velocity, wall_contacts, wall_distance,
                       wall_is_active, wall_material, wall_max_approach_speed, wall_max_surface_speed)
from dem.walls.motion import theta_omega


def _out(n=4):
    return np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, np.int64)


def test_plane_contact_overlap_normal():
    ws = WallSet()
    ws.add_plane((0.0, -0.01, 0.0), (0.0, 2.0, 0.0), material=3)
    W = ws.compile()
    ov, nn, vw, kk = _out()
    n = wall_contacts(W, 0, 0.0, 0.3, -0.0095, 0.1, 0.001, ov, nn, vw, kk)
    assert n == 1
    assert ov[0] == pytest.approx(0.0005, rel=1e-12)
    assert np.allclose(nn[0], [0, 1, 0])
    assert np.allclose(vw[0], 0.0) and kk[0] == 0
    assert wall_contacts(W, 0, 0.0, 0.3, -0.0089, 0.1, 0.001, ov, nn, vw, kk) == 0
    assert wall_distance(W, 0, 0.0, 0.3, -0.0089, 0.1) == pytest.approx(0.0011, rel=1e-12)
    assert wall_material(W, 0) == 3


def test_rotating_plane_normal_and_surface_velocity():
    # plane y = 0 turning about the z axis through the origin at ω: after θ = ω t its normal is R(θ) e_y
    om = 2.0
    ws = WallSet()
    ws.add_plane((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), rotation=((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), om))
    W = ws.compile()
    t = 0.3
    th = om * t
    n_exp = np.array([-math.sin(th), math.cos(th), 0.0])
    p = 0.05 * np.array([math.cos(th), math.sin(th), 0.0]) + 0.0008 * n_exp
    ov, nn, vw, kk = _out()
    assert wall_contacts(W, 0, t, *p, 0.001, ov, nn, vw, kk) == 1
    assert ov[0] == pytest.approx(0.0002, abs=1e-15)
    assert np.allclose(nn[0], n_exp, atol=1e-14)
    x = p - nn[0] * (0.001 - ov[0])
    assert np.allclose(vw[0], np.cross([0, 0, om], x), atol=1e-14)
    assert wall_max_surface_speed(W, 0, t) == math.inf
    assert wall_max_approach_speed(W, 0, t) == math.inf


def test_omega_schedule_and_set_omega_keep_theta_continuous():
    ws = WallSet()
    ws.add_cylinder((0, 0, 0), (0, 0, 1), 0.02, 0.0, 0.1, inner=False,
                    rotation=((0, 0, 0), (0, 0, 1), ([0.0, 1.0], [1.0, 3.0])))
    W = ws.compile()
    assert theta_omega(W, 0, 0.5) == pytest.approx((0.5, 1.0))
    assert theta_omega(W, 0, 2.0) == pytest.approx((1.0 + 3.0, 3.0))
    set_omega(W, 0, -2.0, 1.5)
    th, om = theta_omega(W, 0, 2.5)
    assert om == -2.0 and th == pytest.approx(1.0 + 1.5 - 2.0)
    # spinning about its own axis: the distance field does not move, the surface does
    assert wall_max_approach_speed(W, 0, 2.5) == 0.0
    assert wall_max_surface_speed(W, 0, 2.5) == pytest.approx(2.0 * 0.02, rel=0.1)


def test_translation_and_set_velocity():
    ws = WallSet()
    ws.add_plane((0, 0, 0), (0, 0, 1), velocity=(0, 0, 0.1))
    W = ws.compile()
    assert wall_distance(W, 0, 2.0, 0, 0, 1.0) == pytest.approx(0.8)
    set_velocity(W, 0, (0, 0, -0.1), 2.0)
    assert wall_distance(W, 0, 3.0, 0, 0, 1.0) == pytest.approx(0.9)
    ov, nn, vw, kk = _out()
    assert wall_contacts(W, 0, 3.0, 0, 0, 0.1005, 0.001, ov, nn, vw, kk) == 1
    assert np.allclose(vw[0], [0, 0, -0.1])


def test_active_window():
    ws = WallSet()
    ws.add_plane((0, 0, 0), (0, 0, 1), active=(0.0, 1.0))
    W = ws.compile()
    ov, nn, vw, kk = _out()
    assert wall_is_active(W, 0, 0.5) and not wall_is_active(W, 0, 1.0)
    assert wall_contacts(W, 0, 0.5, 0, 0, 0.0005, 0.001, ov, nn, vw, kk) == 1
    assert wall_contacts(W, 0, 1.5, 0, 0, 0.0005, 0.001, ov, nn, vw, kk) == 0
    set_active(W, 0, 0.0, 2.0)
    assert wall_contacts(W, 0, 1.5, 0, 0, 0.0005, 0.001, ov, nn, vw, kk) == 1


@pytest.mark.parametrize("call, word", [
    (lambda ws: ws.add_plane((0, 0, 0), (0, 0, 0)), "normal"),
    (lambda ws: ws.add_cylinder((0, 0, 0), (0, 0, 1), -1.0, 0, 1), "radius"),
    (lambda ws: ws.add_helicoid((0, 0, 0), (0, 0, 1), 0.02, 0.01, 0.009, 0.005, 0, 0.1), "r_outer"),
    (lambda ws: ws.add_helicoid((0, 0, 0), (0, 0, 1), 0.02, 0.01, 0.02, 0.03, 0, 0.1), "thickness"),
    (lambda ws: ws.add_plane((0, 0, 0), (0, 0, 1), material=-1), "material"),
    (lambda ws: ws.add_plane((0, 0, 0), (0, 0, 1), active=(2, 1)), "active"),
    (lambda ws: ws.add_mesh(np.zeros((3, 3)), np.array([[0, 1, 5]])), "faces"),
])
def test_bad_input_names_parameter(call, word):
    with pytest.raises(WallInputError, match=word):
        call(WallSet())


def test_nan_position_gives_no_contact_never_nan():
    ws = WallSet()
    ws.add_plane((0, 0, 0), (0, 0, 1))
    ws.add_helicoid((0, 0, 0), (0, 0, 1), 0.0195, 0.0095, 0.0175, 0.005, 0.0, 0.1)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    ws.add_mesh(V, np.array([[0, 1, 2]]))
    W = ws.compile()
    ov, nn, vw, kk = _out()
    for w in range(3):
        assert wall_contacts(W, w, 0.0, math.nan, 0.01, 0.0, 0.001, ov, nn, vw, kk) == 0


def test_capacity_keeps_deepest_contact():
    # sphere bridging two flights (gap 2.5 mm < 2r): two contacts; with one slot the deeper one is kept
    ws = WallSet()
    ws.add_helicoid((0, 0, 0), (0, 0, 1), 0.0195, 0.0095, 0.0175, 0.017, 0.0, 0.1)
    W = ws.compile()
    q = (0.014, 0.0, 0.5 * 0.0195 + 2 * 0.0195 + 2e-4)
    ov, nn, vw, kk = _out(4)
    assert wall_contacts(W, 0, 0.0, *q, 0.0015, ov, nn, vw, kk) == 2
    deepest = ov[:2].max()
    ov1, nn1, vw1, kk1 = _out(1)
    assert wall_contacts(W, 0, 0.0, *q, 0.0015, ov1, nn1, vw1, kk1) == 1
    assert ov1[0] == pytest.approx(deepest, rel=1e-12)


def test_set_omega_errors_and_add_stl_missing_file(tmp_path):
    ws = WallSet()
    ws.add_plane((0, 0, 0), (0, 0, 1))
    ws.add_plane((0, 0, 0), (0, 0, 1), rotation=((0, 0, 0), (0, 0, 1), 0.0))
    W = ws.compile()
    with pytest.raises(WallInputError, match="no rotation axis"):
        set_omega(W, 0, 1.0, 0.0)
    with pytest.raises(WallInputError, match="out of range"):
        set_omega(W, 5, 1.0, 0.0)
    for k in range(31):
        set_omega(W, 1, 1.0 + k, 0.1 * (k + 1))
    with pytest.raises(WallInputError, match="schedule full"):
        set_omega(W, 1, 0.0, 10.0)
    with pytest.raises(WallInputError, match="does not exist"):
        WallSet().add_stl(str(tmp_path / "missing.stl"))


def test_box_faces_point_inwards():
    ws = WallSet()
    ws.add_box_faces((0, 0, 0), (0.01, 0.02, 0.03))
    W = ws.compile()
    ov, nn, vw, kk = _out()
    c = np.array([0.005, 0.01, 0.015])
    for w in range(6):
        a = np.array([W.basis[w, 2, 0], W.basis[w, 2, 1], W.basis[w, 2, 2]])
        o = np.array(W.origin[w])
        assert (c - o) @ a > 0        # the plate normal points to the box centre


def test_sector_cylinder_window():
    # casing R = 19.5 mm with the sector 60° < φ < 120° (the hopper opening, +y side) removed
    R = 0.0195
    ws = WallSet()
    ws.add_cylinder((0, 0, 0), (0, 0, 1), R, 0.0, 0.1, phi_range=(math.radians(120), math.radians(420)),
                    u_dir=(1, 0, 0), rotation=((0, 0, 0), (0, 0, 1), 0.0))
    W = ws.compile()
    ov, nn, vw, kk = _out()
    r = 0.0009
    # below the opening (φ = 270°): the full cylinder's contact
    assert wall_contacts(W, 0, 0.0, 0.0, -(R - 0.0008), 0.05, r, ov, nn, vw, kk) == 1
    assert ov[0] == pytest.approx(1e-4) and np.allclose(nn[0], [0, 1, 0])
    # in the opening, on its axis plane (φ = 90°): nothing within r unless next to an edge
    assert wall_contacts(W, 0, 0.0, 0.0, R - 0.0008, 0.05, r, ov, nn, vw, kk) == 0
    # just inside the opening next to its edge at φ = 60°: distance to the straight boundary line
    phi = math.radians(62.0)
    p = np.array([R * math.cos(phi), R * math.sin(phi), 0.05])
    d_edge = 2 * R * math.sin(math.radians(1.0))
    assert wall_distance(W, 0, 0.0, *p) == pytest.approx(d_edge, rel=1e-12)
    assert wall_max_approach_speed(W, 0, 0.0) == 0.0 and W.spin_sym[0] == 0
