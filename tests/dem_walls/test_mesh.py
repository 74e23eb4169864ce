"""Triangle-mesh walls: one continuous contact across shared edges/vertices, two in a concave corner, lower-bound
distance, STL round trip, triangulations closed and on the surface."""
import math

import numpy as np
import pytest

from dem.walls import WallSet, triangulate, wall_contacts, wall_distance
from dem.walls.mesh import closest_point_triangle
from dem.walls.verify import _quasi_static_path


def _out(n=8):
    return np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, np.int64)


def _fan_square(L=0.01):
    """Square [0, L]² in z = 0 as a fan of 8 triangles about its centre vertex (shared edges and a vertex)."""
    V = [(L / 2, L / 2, 0.0)]
    ring = [(0, 0), (L / 2, 0), (L, 0), (L, L / 2), (L, L), (L / 2, L), (0, L), (0, L / 2)]
    V += [(x, y, 0.0) for x, y in ring]
    F = [(0, 1 + i, 1 + (i + 1) % 8) for i in range(8)]
    return np.array(V), np.array(F)


def test_flat_fan_sliding_one_contact_exact_overlap_same_key():
    V, F = _fan_square()
    ws = WallSet()
    ws.add_mesh(V, F)
    W = ws.compile()
    ov, nn, vw, kk = _out()
    r = 0.001
    keys = set()
    # straight paths through the centre vertex, along edges and across them
    for a in np.linspace(0.0, 2 * math.pi, 13):
        for s in np.linspace(-0.004, 0.004, 41):
            p = (0.005 + s * math.cos(a), 0.005 + s * math.sin(a), 0.0009)
            n = wall_contacts(W, 0, 0.0, *p, r, ov, nn, vw, kk)
            assert n == 1
            assert ov[0] == pytest.approx(1e-4, abs=1e-15)
            assert np.allclose(nn[0], [0, 0, 1])
            keys.add(int(kk[0]))
    assert len(keys) == 1


def _box_mesh(lo, hi):
    res = max(hi - lo) / 3
    ws = WallSet()
    idx = ws.add_box_faces(lo, hi)
    V, F, off = [], [], 0
    for w in idx:
        v, f = ws.triangulate_wall(w, res)
        V.append(v)
        F.append(f + off)
        off += len(v)
    return np.concatenate(V), np.concatenate(F)


def test_concave_corner_two_contacts_convex_edge_one():
    V, F = _box_mesh(np.zeros(3), np.full(3, 0.01))
    ws = WallSet()
    ws.add_mesh(V, F)
    W = ws.compile()
    ov, nn, vw, kk = _out()
    r = 0.001
    # inside, in the corner of floor z = 0 and wall x = 0: two contacts, distinct keys
    n = wall_contacts(W, 0, 0.0, 0.0009, 0.005, 0.0008, r, ov, nn, vw, kk)
    assert n == 2
    assert sorted(np.round(ov[:2], 12)) == sorted([1e-4, 2e-4])
    assert kk[0] != kk[1]
    # outside, over the edge x = 0, z = 0 of the box: one edge contact with the exact edge distance
    p = np.array([-0.0006, 0.004, -0.0006])
    n = wall_contacts(W, 0, 0.0, *p, r, ov, nn, vw, kk)
    assert n == 1
    assert ov[0] == pytest.approx(r - math.sqrt(2) * 0.0006, abs=1e-15)
    assert np.allclose(nn[0], [-1 / math.sqrt(2), 0, -1 / math.sqrt(2)])


def test_coarse_facets_show_documented_limit():
    """Facet angle above sqrt(2δ/r): a real second (valley) contact appears; below: always one contact."""
    R, r, Y = 0.0195, 0.001, 1e8
    F = 4 / 3 * Y * math.sqrt(r) * (1e-5) ** 1.5     # δ/r = 1 %, limit sqrt(0.02) = 0.141 rad
    phis = np.linspace(0.0, 1.0, 300)
    zs = np.full(300, 0.03)
    counts = {}
    for nseg in (12, 96):
        V, Fc = triangulate("cylinder", dict(axis_point=np.zeros(3), axis_dir=np.array([0, 0, 1.0]), radius=R,
                                             z_min=0.0, z_max=0.06, inner=True), 2 * math.pi * R / nseg)
        ws = WallSet()
        ws.add_mesh(V, Fc)
        out = np.zeros((300, 4))
        _quasi_static_path(ws.compile(), 0, R, r, Y, F, True, phis, zs, out)
        counts[nseg] = int(out[:, 2].max())
    assert counts[96] == 1 and counts[12] == 2


def test_mesh_distance_is_lower_bound_and_exact_nearby():
    V, F = triangulate("helicoid", dict(axis_point=np.zeros(3), axis_dir=np.array([0, 0, 1.0]), pitch=0.0195,
                                        r_inner=0.0095, r_outer=0.0175, thickness=0.005, z_start=0.0, z_end=0.02,
                                        handedness=1), 0.002)
    ws = WallSet()
    ws.add_mesh(V, F)
    W = ws.compile()
    h = W.grid_h[0]
    X = V[F]
    rng = np.random.default_rng(3)
    for _ in range(60):
        p = rng.uniform([-0.025, -0.025, -0.01], [0.025, 0.025, 0.03])
        exact = min(np.linalg.norm(p - np.array(closest_point_triangle(*p, T))) for T in X)
        lb = wall_distance(W, 0, 0.0, *p)
        assert lb <= exact + 1e-15
        if exact < h:
            assert lb == pytest.approx(exact, abs=1e-15)


@pytest.mark.parametrize("kind, params", [
    ("roll", dict(center=np.array([0, 0.053, 0.21]), axis_dir=np.array([1.0, 0, 0]), radius=0.05, width=0.038)),
    ("helicoid", dict(axis_point=np.zeros(3), axis_dir=np.array([0, 0, 1.0]), pitch=0.0195, r_inner=0.0095,
                      r_outer=0.0175, thickness=0.005, z_start=0.0, z_end=0.03, handedness=-1, phase=0.3)),
])
def test_triangulation_closed_and_on_surface(kind, params):
    V, F = triangulate(kind, params, 0.003)
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    assert np.all(counts == 2)            # closed, manifold
    ws = WallSet()
    if kind == "roll":
        ws.add_roll(params["center"], params["radius"], params["width"])
    else:
        ws.add_helicoid(params["axis_point"], params["axis_dir"], params["pitch"], params["r_inner"],
                        params["r_outer"], params["thickness"], params["z_start"], params["z_end"],
                        handedness=params["handedness"], phase=params["phase"])
    W = ws.compile()
    d = np.array([wall_distance(W, 0, 0.0, *v) for v in V])
    assert np.max(np.abs(d)) < 1e-12


def test_stl_round_trip(tmp_path):
    ws = WallSet()
    ws.add_cylinder((0, 0, 0), (0, 0, 1), 0.0195, 0.0, 0.05, inner=True)
    ws.add_roll((0, 0.053, 0.21), 0.05, 0.038)
    path = str(tmp_path / "device.stl")
    ws.to_stl(path, 0.004)
    n_expected = sum(len(ws.triangulate_wall(w, 0.004)[1]) for w in range(2))
    ws2 = WallSet()
    ws2.add_stl(path)
    W2 = ws2.compile()
    assert W2.mesh_ntri[0] == n_expected
    ov, nn, vw, kk = _out()
    # a sphere touching the roll's flat end from outside: same overlap as the analytic roll
    n = wall_contacts(W2, 0, 0.0, 0.019 + 0.0008, 0.053, 0.21, 0.001, ov, nn, vw, kk)
    assert n == 1 and ov[0] == pytest.approx(2e-4, abs=1e-9)
