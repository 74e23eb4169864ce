"""Analytic shapes: contact normals and overlaps against the independent reference nearest point, inside points,
rotating helicoid = helicoid with shifted phase, surface velocity of rotating walls."""
import math

import numpy as np
import pytest

from dem.walls import WallSet, triangulate, wall_contacts, wall_distance, wall_max_surface_speed
from dem.walls.reference import inside_solid, reference_distance
from dem.walls.verify import _shapes


def _out(n=4):
    return np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, np.int64)


@pytest.fixture(scope="module")
def shapes():
    ws = WallSet()
    out = [(kind, getattr(ws, m)(*a, **kw)) for kind, m, a, kw in _shapes()]
    return ws, ws.compile(), out


def test_contact_normal_and_overlap_match_reference(shapes):
    ws, W, added = shapes
    rng = np.random.default_rng(5)
    r = 0.0015
    ov, nn, vw, kk = _out()
    for label, w in added:
        kind = ws.walls[w]["shape"]
        if kind == "plane":
            continue
        p = ws.walls[w]["params"]
        V, _ = triangulate(kind, p, 0.004)
        checked = 0
        while checked < 4:
            q = V[rng.integers(len(V))] + rng.normal(size=3) * 6e-4
            if inside_solid(kind, p, q):
                continue
            dref, qref = reference_distance(kind, p, q)
            if dref >= r or dref < 1e-5:
                continue
            n = wall_contacts(W, w, 0.0, *q, r, ov, nn, vw, kk)
            assert n == 1, kind
            assert ov[0] == pytest.approx(r - dref, abs=1e-12), kind
            assert np.allclose(nn[0], (q - qref) / dref, atol=1e-6), kind
            checked += 1


def test_inside_solids_negative_distance_pushed_out():
    ws = WallSet()
    ws.add_roll((0, 0, 0), 0.05, 0.038)
    wh = ws.add_helicoid((0, 0, 0), (0, 0, 1), 0.0195, 0.0095, 0.0175, 0.005, 0.0, 0.06)
    W = ws.compile()
    ov, nn, vw, kk = _out()
    # inside the roll, 1 mm below its rim face: depth 1 mm, normal radial
    assert wall_distance(W, 0, 0.0, 0.0, 0.049, 0.0) == pytest.approx(-0.001)
    assert wall_contacts(W, 0, 0.0, 0.0, 0.049, 0.0, 0.0009, ov, nn, vw, kk) == 1
    assert ov[0] == pytest.approx(0.0019) and np.allclose(nn[0], [0, 1, 0])
    # inside the blade, 0.3 mm below the rim face, on the centre helix: rim face nearest
    lam = 0.0195 / (2 * math.pi)
    psi = 2 * math.pi + 0.7
    q = (0.0172 * math.cos(psi), 0.0172 * math.sin(psi), lam * psi)
    assert wall_distance(W, wh, 0.0, *q) == pytest.approx(-0.0003, rel=1e-9)
    assert wall_contacts(W, wh, 0.0, *q, 0.0009, ov, nn, vw, kk) == 1
    assert np.allclose(nn[0], [math.cos(psi), math.sin(psi), 0.0])


def test_flight_between_turns_two_sided_contacts_keys():
    # a sphere larger than the gap between flights touches the upper flank of one turn and the lower of the next
    pitch, t = 0.0195, 0.017
    ws = WallSet()
    ws.add_helicoid((0, 0, 0), (0, 0, 1), pitch, 0.0095, 0.0175, t, 0.0, 0.1)
    W = ws.compile()
    ov, nn, vw, kk = _out()
    q = (0.014, 0.0, 0.5 * pitch + 2 * pitch)
    n = wall_contacts(W, 0, 0.0, *q, 0.0015, ov, nn, vw, kk)
    assert n == 2 and sorted(kk[:2]) == [0, 1]
    assert nn[0, 2] * nn[1, 2] < 0
    assert ov[0] == pytest.approx(ov[1], rel=1e-9)


def test_rotating_helicoid_equals_phase_shifted_helicoid_and_surface_velocity():
    om, t = 5.0265, 0.37      # 48 rpm
    args = ((0, 0, 0), (0, 0, 1), 0.0195, 0.0095, 0.0175, 0.005, 0.0, 0.15)
    ws = WallSet()
    ws.add_helicoid(*args, rotation=((0, 0, 0), (0, 0, 1), om))
    ws.add_helicoid(*args, phase=om * t)
    W = ws.compile()
    rng = np.random.default_rng(2)
    ov, nn, vw, kk = _out()
    ov2, nn2, vw2, kk2 = _out()
    hits = 0
    for _ in range(400):
        q = rng.uniform([-0.019, -0.019, 0.0], [0.019, 0.019, 0.15])
        assert wall_distance(W, 0, t, *q) == pytest.approx(wall_distance(W, 1, t, *q), abs=1e-13)
        n = wall_contacts(W, 0, t, *q, 0.0015, ov, nn, vw, kk)
        n2 = wall_contacts(W, 1, t, *q, 0.0015, ov2, nn2, vw2, kk2)
        assert n == n2
        for i in range(n):
            hits += 1
            assert ov[i] == pytest.approx(ov2[i], abs=1e-13) and np.allclose(nn[i], nn2[i], atol=1e-10)
            x = np.array(q) - nn[i] * (0.0015 - ov[i])
            assert np.allclose(vw[i], np.cross([0, 0, om], x), atol=1e-12)
            assert np.allclose(vw2[i], 0.0)
    assert hits > 5
    assert wall_max_surface_speed(W, 0, t) >= om * 0.0175


def test_roll_surface_speed_and_symmetry():
    omR = 0.63
    ws = WallSet()
    ws.add_roll((0, 0.0518, 0.21), 0.05, 0.038, rotation=((0, 0.0518, 0.21), (1, 0, 0), omR))
    W = ws.compile()
    from dem.walls import wall_max_approach_speed
    assert wall_max_approach_speed(W, 0, 1.0) == 0.0
    assert wall_max_surface_speed(W, 0, 1.0) >= omR * 0.05
    ov, nn, vw, kk = _out()
    # a particle in the gap below the roll (roll bottom at y = 1.8 mm, centre at y = 1.0 mm, r = 0.9 mm):
    # overlap 0.1 mm, normal −y, surface velocity ω_R e_x × (x − c) = ω_R e_x × (−R e_y) = −ω_R R e_z at the lowest point
    n = wall_contacts(W, 0, 1.0, 0.0, 0.0010, 0.21, 0.0009, ov, nn, vw, kk)
    assert n == 1 and ov[0] == pytest.approx(1e-4) and np.allclose(nn[0], [0, -1, 0])
    assert np.allclose(vw[0], [0.0, 0.0, -omR * 0.05])


def test_flight_end_faces_single_contact_exact():
    params = dict(axis_point=np.zeros(3), axis_dir=np.array([0, 0, 1.0]), pitch=0.0195, r_inner=0.0095,
                  r_outer=0.0175, thickness=0.005, z_start=0.01, z_end=0.05, handedness=1, phase=0.3)
    ws = WallSet()
    ws.add_helicoid(params["axis_point"], params["axis_dir"], 0.0195, 0.0095, 0.0175, 0.005, 0.01, 0.05,
                    phase=0.3)
    W = ws.compile()
    V, _ = triangulate("helicoid", params, 0.002)
    from dem.walls.triangulate import helicoid_param
    lam, ps, pe, zref = helicoid_param(params)
    # vertices of the two radial end faces
    ang = np.arctan2(V[:, 1], V[:, 0])
    ends = V[(np.abs(np.angle(np.exp(1j * (ang - ps)))) < 1e-9) | (np.abs(np.angle(np.exp(1j * (ang - pe)))) < 1e-9)]
    rng = np.random.default_rng(11)
    ov, nn, vw, kk = _out()
    r = 0.0012
    done = 0
    while done < 12:
        q = ends[rng.integers(len(ends))] + rng.normal(size=3) * 5e-4
        if inside_solid("helicoid", params, q):
            continue
        dref, qref = reference_distance("helicoid", params, q)
        if not 1e-5 < dref < r:
            continue
        assert wall_contacts(W, 0, 0.0, *q, r, ov, nn, vw, kk) == 1
        assert ov[0] == pytest.approx(r - dref, abs=1e-12)
        assert np.allclose(nn[0], (q - qref) / dref, atol=1e-6)
        done += 1
