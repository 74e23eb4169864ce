"""The B050H geometry from scene parameters: Table 3.3 consistency, motion senses, exact walls, pre-fill."""
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

import dem.walls as W
from dem.scenes.b050h import GeometryError, b050h_geometry, chamber_half_width, inside_device
from dem.scenes.prefill import prefill
from dem.scenes.walls import build_device_walls, part_triangles
from dem.scenes.window_cylinder import window_closest
from pipeline.scene import load_scene, parse_scene

from tests.conftest import ROOT

PAPER = ROOT / "scenes" / "b050h_paper.yaml"
TINY = ROOT / "scenes" / "tiny.yaml"


@pytest.fixture(scope="module")
def paper():
    return b050h_geometry(load_scene(PAPER))


@pytest.fixture(scope="module")
def tiny():
    s = load_scene(TINY)
    g = b050h_geometry(s)
    return s, g, build_device_walls(g)


def test_rolls_meet_the_chamber_walls_at_z2_of_table_3_3(paper):
    # roll surface |y| = R + δ/2 − sqrt(R² − (z − z4)²) reaches w/2 = 3 cm at z2 = 16.5 cm (Table 3.3)
    assert paper.z_meet == pytest.approx(0.165, abs=2e-5)
    assert paper.y_roll == pytest.approx(0.05 + 0.0018)


def test_geometry_follows_the_scene_parameters():
    data = load_scene(PAPER).model_dump(mode="json")
    data["device"]["screw"]["pitch"] = 0.03
    data["device"]["screw"]["rotation"] = "counterclockwise"
    g = b050h_geometry(parse_scene(data))
    fl = next(p for p in g.parts if p.name == "flight").params
    assert fl["pitch"] == 0.03 and fl["handedness"] == -1 and g.omega_screw > 0
    assert chamber_half_width(g, g.z1) == pytest.approx(0.03)
    assert chamber_half_width(g, g.z1 + g.taper) == pytest.approx(0.019)


def test_a_taper_longer_than_the_free_chamber_is_refused_with_the_key():
    data = load_scene(PAPER).model_dump(mode="json")
    data["device"]["chamber"]["taper_length"] = 0.02
    with pytest.raises(GeometryError, match="taper_length"):
        b050h_geometry(parse_scene(data))


def _contact(dw, name, t, p, r):
    arr = dw.arrays
    w = dw.index[name]
    ov = np.zeros(4)
    nrm = np.zeros((4, 3))
    vw = np.zeros((4, 3))
    key = np.zeros(4, np.int64)
    n = W.wall_contacts(arr, w, t, p[0], p[1], p[2], r, ov, nrm, vw, key)
    return n, ov[:n], nrm[:n], vw[:n]


def test_flight_flanks_push_downstream_and_rolls_move_with_the_flow_at_the_gap(tiny):
    s, g, dw = tiny
    dw.set_operational(0.0)
    r = s.particles.radius
    # a sphere just downstream of the flight at the top (φ = π/2), touching its +z flank
    rho = 0.5 * (g.R_S + g.R_B)
    psi = 0.5 * math.pi
    z_flank = g.t_flight / 2 + g.lam * psi + g.t_flight / 2
    n, ov, nrm, vw = _contact(dw, "flight", 0.0, [0.0, rho, z_flank + 0.9 * r], r)
    assert n == 1 and nrm[0, 2] > 0.9
    assert np.dot(vw[0], nrm[0]) > 0          # the flank approaches the particle: pushes it along +z
    # rolls: surface velocity at the narrowest gap points along +z for both rolls (ω_R R)
    for name, y in (("roll_upper", g.gap / 2 - 0.5 * r), ("roll_lower", -g.gap / 2 + 0.5 * r)):
        n, ov, nrm, vw = _contact(dw, name, 0.0, [0.0, y, g.z4], r)
        assert n == 1
        assert vw[0, 2] == pytest.approx(g.omega_roll * g.R, rel=0.05)
    dw.set_loading(0.0, 0.25)


def test_casing_sector_matches_an_independent_sector_distance(tiny):
    s, g, dw = tiny
    part = next(p for p in g.parts if p.name == "casing_window")
    pb, pa2 = part.params["phi_range"]
    pa = pa2 - 2 * math.pi
    rng = np.random.default_rng(4)
    rm = g.r_max
    phi = rng.uniform(-math.pi, math.pi, 400)
    rho = g.R_C - rng.uniform(0.1, 0.95, 400) * rm
    z = rng.uniform(g.hopper_z0 + 0.002, g.hopper_z1 - 0.002, 400)
    P = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], 1)
    sagitta = 1e-12      # exact analytic sector in dem.walls
    n_in = 0
    for p in P:
        d_exact = window_closest(g.R_C, part.params["z_min"], part.params["z_max"], pa, pb, *p)[0]
        n, ov, nrm, vw = _contact(dw, "casing_window", 0.0, p, rm)
        if d_exact < rm - 2 * sagitta:
            n_in += 1
            assert n >= 1 and rm - ov.max() == pytest.approx(d_exact, abs=2 * sagitta + 1e-12)
        elif d_exact > rm + 2 * sagitta:
            assert n == 0
    assert n_in > 100
    V, F = part_triangles(part, 0.001)
    assert np.allclose(np.hypot(V[:, 0], V[:, 1]), g.R_C)


def test_prefill_places_non_overlapping_spheres_inside_the_device_clear_of_the_walls(tiny):
    s, g, dw = tiny
    x, r = prefill(g, dw, s.particles.radius, s.particles.polydispersity, np.random.default_rng(0))
    assert len(x) > 300
    assert np.all(inside_device(g, x))
    assert np.all(dw.min_distance(x) > r)
    pairs = cKDTree(x).query_pairs(2 * s.particles.r_max, output_type="ndarray")
    if len(pairs):
        d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
        assert np.all(d >= r[pairs[:, 0]] + r[pairs[:, 1]])
    assert np.all((r >= s.particles.r_min - 1e-15) & (r <= s.particles.r_max + 1e-15))


def test_every_wall_triangulates_for_stl_and_mesh_runs(tiny):
    s, g, dw = tiny
    for p in g.parts:
        V, F = part_triangles(p, 2 * g.r_max)
        assert len(F) > 0 and np.all(np.isfinite(V))


def test_top_up_fills_only_free_sites_of_the_box_and_respects_the_cap(tiny):
    from dem.scenes.prefill import top_up
    s, g, dw = tiny
    rng = np.random.default_rng(5)
    rm = s.particles.r_max
    lo = np.array([-g.hopper_w / 2 + rm, g.hopper_h - 0.01, g.hopper_z0 + rm])
    hi = np.array([g.hopper_w / 2 - rm, g.hopper_h - rm, g.hopper_z1 - rm])
    x1, r1 = top_up(g, dw, lo, hi, np.zeros((0, 3)), s.particles.radius, s.particles.polydispersity, rng, 10**6, 0)
    assert len(x1) > 10 and np.all((x1 >= lo) & (x1 <= hi))
    x2, r2 = top_up(g, dw, lo, hi, x1, s.particles.radius, s.particles.polydispersity, rng, 10**6, 0)
    if len(x2):
        d, _ = cKDTree(x1).query(x2)
        assert np.all(d > r2 + rm)
    x3, _ = top_up(g, dw, lo, hi, np.zeros((0, 3)), s.particles.radius, s.particles.polydispersity, rng, 7, 0)
    assert len(x3) == 7


def test_mesh_mode_builds_the_same_device(tiny):
    s, g, dw = tiny
    dm = build_device_walls(g, mode="mesh")
    assert set(dm.index) == set(dw.index)
    rng = np.random.default_rng(9)
    x, r = prefill(g, dw, s.particles.radius, s.particles.polydispersity, rng)
    # every analytic pre-fill site is also clear of the triangulated walls up to the facet sagitta (edges <= r_max)
    sag = g.r_max ** 2 / (8 * g.R_S)        # largest facet sagitta (edges <= r_max on the smallest radius)
    worst = 0.0
    for p, rr in zip(x, r):
        for name in dm.index:
            n, ov, nrm, vw = _contact(dm, name, 0.0, p, rr)
            if n:
                worst = max(worst, float(ov.max()))
    assert worst <= sag
