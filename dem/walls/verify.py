"""Verification cases of dem.walls (``run_cases(quick)``, dicts in the project's verify format).

* ``wall_distance_<shape>`` (plane, rectangle, cylinder, cone, cylinder_sector (casing with a window),
  annulus_sector, disc, annulus, roll, helicoid; quantity ``max_distance_error``, m): exact distance of each analytic shape against the
  independent parametric nearest-point reference (dem.walls.reference) at random points around the surface, half of
  them seeded at edges, rims and corners (vertices of a coarse triangulation) with offsets up to a few mm;
  ``rel_error`` = max |d − d_ref| / 1 mm (particle-radius scale). Points inside solids are left out (they get a
  negative distance, checked separately in the tests).
* ``stl_wall_edge_continuity`` (``max_force_deviation``) and ``stl_wall_edge_continuity_outer``: a sphere pressed by
  a constant radial load F against the inside (outside) of a triangulated cylinder and driven quasi-statically along
  a helical path across many facet edges and vertices (the mesh written by ``WallSet.to_stl`` and read back by
  ``WallSet.add_stl``). At every step the radial position is solved (bisection) so
  that the radial component of the summed Hertz forces F_i = (4/3) Y* sqrt(r) δ_i^{3/2} (dem-contact.md, wall
  R* = r) balances F; measured is max over steps of | |Σ F_i n_i| − F_ana | / F_ana with F_ana the force against the
  analytic cylinder at the same load (= F), plus the overlap deviation max |δ_max − δ_ana| / δ_ana in its own case.
  A double contact at an edge would split the load (δ drops by 2^{2/3}), a leak would lose it.
* ``stl_wall_dynamic_flat_mesh`` (full set only): the DEM engine drives a sphere from sliding to rolling across a
  triangulated square and across its plane; trajectories must agree (see :func:`dynamic_flat_mesh_case`).
* ``helicoid_mesh_force`` (``force_deviation``): sphere centres placed at overlap δ0 from the analytic flight (flanks,
  rim, edges, end faces; random), Hertz force vector from the analytic helicoid vs from a fine triangulation of it
  (``triangulate('helicoid', ...)``): max |F_mesh − F_ana| / |F_ana|.
"""
from __future__ import annotations

import math
import os
import tempfile

import numpy as np
from numba import njit

from dem.contact import ContactModel
from dem.engine import Simulation
from dem.setup import Callback, DemSetup, Particles
from dem.materials import Material, MaterialTable
from pipeline.verification import Case, Catalogue

from .builder import WallSet
from .kernels import wall_contacts, wall_distance
from .reference import inside_solid, reference_distance
from .triangulate import triangulate

__all__ = ["run_cases", "CATALOGUE",
           "distance_cases", "edge_continuity_cases", "helicoid_mesh_case", "dynamic_flat_mesh_case",
           "hertz_force"]

_R_SCALE = 1e-3


def _catalogue():
    edge = "the same sphere against the analytic cylinder (quasi-static helical path, Hertz)"
    return Catalogue(__name__, [
        *[Case(f"wall_distance_{label}", "max_distance_error", 1e-7, "independent parametric nearest-point reference "
               "(dem.walls.reference); error relative to 1 mm") for label, *_ in _shapes()],
        Case("stl_wall_edge_continuity", "max_force_deviation", 0.01, edge + ", inside"),
        Case("stl_wall_edge_continuity_overlap", "max_overlap_deviation", 0.01, edge + ", inside"),
        Case("stl_wall_edge_continuity_outer", "max_force_deviation", 0.01, edge + ", outside"),
        Case("stl_wall_edge_continuity_outer_overlap", "max_overlap_deviation", 0.01, edge + ", outside"),
        Case("helicoid_mesh_force", "force_deviation", 0.01, "Hertz force vector against the analytic helicoid"),
        Case("stl_wall_dynamic_flat_mesh", "max_trajectory_deviation", 1e-6, "the same engine run on the analytic "
             "plane (trajectory deviation over path length)", quick=False),
    ])


def _shapes():
    """The analytic test shapes (B050H-like sizes, m): list of (label, add_* method name, args, kwargs)."""
    return [
        ("plane", "add_plane", ((0.0, -0.01, 0.0), (0.3, 1.0, 0.2)), {}),
        ("rectangle", "add_rectangle", ((0.0, 0.0, 0.0), (0.02, 0.0, 0.0), (0.0, 0.006, 0.008)), {}),
        ("cylinder", "add_cylinder", ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0195, 0.0, 0.05), dict(inner=True)),
        ("cone", "add_cone", ((0.0, 0.02, 0.03), (0.0, 1.0, 0.0), 0.01, 0.0, 0.03, 0.03), {}),
        ("cylinder_sector", "add_cylinder", ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0195, 0.0, 0.05),
         dict(inner=True, phi_range=(2.0, 2.0 + 2 * math.pi - 1.2), u_dir=(1.0, 0.0, 0.0))),
        ("annulus_sector", "add_annulus", ((0.0, 0.0, 0.02), (0.0, 0.0, 1.0), 0.0095, 0.0195),
         dict(phi_range=(-0.5, 1.0))),
        ("disc", "add_disc", ((0.01, 0.0, 0.0), (1.0, 0.0, 1.0), 0.012), {}),
        ("annulus", "add_annulus", ((0.0, 0.0, 0.01), (0.0, 0.0, 1.0), 0.0095, 0.0195), {}),
        ("roll", "add_roll", ((0.0, 0.053, 0.21), 0.05, 0.038), {}),
        ("helicoid", "add_helicoid", ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0195, 0.0095, 0.0175, 0.005, 0.0, 0.15),
         dict(handedness=-1, phase=0.4)),
    ]


CATALOGUE = _catalogue()
_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


def distance_cases(quick=False, seed=12345):
    """One ``wall_distance_<shape>`` case per analytic shape."""
    n_pts = 10 if quick else 80
    cases = []
    rng = np.random.default_rng(seed)
    ws = WallSet()
    added = []
    for kind, meth, args, kw in _shapes():
        added.append((kind, getattr(ws, meth)(*args, **kw)))
    W = ws.compile()
    for label, w in added:
        p = ws.walls[w]["params"]
        kind = ws.walls[w]["shape"]
        size = {"plane": 0.02, "rectangle": 0.01, "roll": 0.038}.get(kind, 0.01)
        V, _ = triangulate(kind, p, 0.25 * size)
        errs = []
        worst = (0.0, None, None)
        tries = 0
        while len(errs) < n_pts and tries < 20 * n_pts:
            tries += 1
            if kind == "plane":
                q = np.asarray(p["point"]) + rng.uniform(-0.01, 0.01, 3)
            else:
                q = V[rng.integers(len(V))] + rng.normal(size=3) * rng.choice([2e-4, 1e-3, 3e-3])
            if inside_solid(kind, p, q):
                continue
            dref, _ = reference_distance(kind, p, q)
            d = wall_distance(W, w, 0.0, q[0], q[1], q[2])
            if kind == "plane":
                dref = float((q - p["point"]) @ p["normal"])  # signed half-space distance
            e = abs(d - dref)
            errs.append(e)
            if e >= worst[0]:
                worst = (e, q.tolist(), dref)
        me = max(errs)
        cases.append(_case(f"wall_distance_{label}", "max_distance_error", "m", 0.0, me, 1e-7,
                           dict(shape=kind, shape_params={k: (v.tolist() if isinstance(v, np.ndarray) else v)
                                                          for k, v in p.items()},
                                n_points=len(errs), seed=seed, worst_point=worst[1], worst_reference=worst[2],
                                reference="parametric patches, 64x64 sampling + brute-force zoom about the 3 best samples",
                                rel_error_scale_m=_R_SCALE), rel_error=me / _R_SCALE))
    return cases


@njit(cache=True)
def hertz_force(Ystar, r, delta):
    """Hertz normal force (N) of a sphere of radius r on a rigid wall: (4/3) Y* sqrt(r) δ^{3/2}."""
    return 4.0 / 3.0 * Ystar * math.sqrt(r) * delta**1.5 if delta > 0.0 else 0.0


@njit(cache=True)
def _radial_force(W, w, px, py, pz, r, Ystar, ex, ey, inner, ov, nn, vw, kk):
    """(radial load carried, |ΣF|, max overlap, n contacts) at the centre p; radial = towards the wall."""
    n = wall_contacts(W, w, 0.0, px, py, pz, r, ov, nn, vw, kk)
    fx = 0.0
    fy = 0.0
    fz = 0.0
    dmax = 0.0
    for i in range(n):
        f = hertz_force(Ystar, r, ov[i])
        fx += f * nn[i, 0]
        fy += f * nn[i, 1]
        fz += f * nn[i, 2]
        dmax = max(dmax, ov[i])
    frad = -(fx * ex + fy * ey) if inner else (fx * ex + fy * ey)
    return frad, math.sqrt(fx * fx + fy * fy + fz * fz), dmax, n


@njit(cache=True)
def _quasi_static_path(W, w, R, r, Ystar, F, inner, phis, zs, out):
    """For each path point solve the radial centre position balancing the load F; out[i] = (|ΣF|, δmax, n, ρc)."""
    ov = np.zeros(8)
    nn = np.zeros((8, 3))
    vw = np.zeros((8, 3))
    kk = np.zeros(8, np.int64)
    delta_F = (3.0 * F / (4.0 * Ystar * math.sqrt(r))) ** (2.0 / 3.0)
    for i in range(phis.shape[0]):
        ex = math.cos(phis[i])
        ey = math.sin(phis[i])
        # centre distance from the axis; inner: larger ρ presses harder, outer: smaller ρ presses harder
        base = R - r if inner else R + r
        lo = -20.0 * delta_F
        hi = 20.0 * delta_F
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            rc = base + mid if inner else base - mid
            frad, fm, dm, n = _radial_force(W, w, rc * ex, rc * ey, zs[i], r, Ystar, ex, ey, inner, ov, nn, vw, kk)
            if frad > F:
                hi = mid
            else:
                lo = mid
        mid = 0.5 * (lo + hi)
        rc = base + mid if inner else base - mid
        frad, fm, dm, n = _radial_force(W, w, rc * ex, rc * ey, zs[i], r, Ystar, ex, ey, inner, ov, nn, vw, kk)
        out[i, 0] = fm
        out[i, 1] = dm
        out[i, 2] = n
        out[i, 3] = rc
    return delta_F


def edge_continuity_cases(quick=False):
    """``stl_wall_edge_continuity`` (inner) and ``..._outer`` cases, force and overlap."""
    R = 0.0195
    r = 0.001
    Ystar = 1.0e8
    delta0 = 0.01 * r
    F = 4.0 / 3.0 * Ystar * math.sqrt(r) * delta0**1.5
    n_seg = 96
    res = 2 * math.pi * R / n_seg
    zlo, zhi = 0.0, 0.06
    n_steps = 400 if quick else 4000
    phis = np.linspace(0.1, 1.6, n_steps)
    zs = np.linspace(0.012, 0.048, n_steps)
    cases = []
    for inner in (True, False):
        p = dict(axis_point=np.zeros(3), axis_dir=np.array([0.0, 0.0, 1.0]), radius=R, z_min=zlo, z_max=zhi,
                 inner=inner)
        ws = WallSet()
        wa = ws.add_cylinder(p["axis_point"], p["axis_dir"], R, zlo, zhi, inner=inner)
        with tempfile.TemporaryDirectory() as tmp:     # the mesh goes through a binary STL file (float32)
            path = os.path.join(tmp, "cylinder.stl")
            ws.to_stl(path, res, walls=[wa])
            wm = ws.add_stl(path)
        n_tri = int(ws.walls[wm]["params"]["n_faces"])
        W = ws.compile()
        out_a = np.zeros((n_steps, 4))
        out_m = np.zeros((n_steps, 4))
        _quasi_static_path(W, wa, R, r, Ystar, F, inner, phis, zs, out_a)
        dF = _quasi_static_path(W, wm, R, r, Ystar, F, inner, phis, zs, out_m)
        fdev = float(np.max(np.abs(out_m[:, 0] - out_a[:, 0]) / out_a[:, 0]))
        ddev = float(np.max(np.abs(out_m[:, 1] - out_a[:, 1]) / out_a[:, 1]))
        # facet angle and the jump-free condition α < sqrt(2 δ / r) (dem.walls.mesh)
        alpha = 2 * math.pi / n_seg
        params = dict(R_cylinder_m=R, sphere_radius_m=r, Ystar_Pa=Ystar, load_N=F, delta_expected_m=dF,
                      inner=inner, n_segments=n_seg, n_triangles=n_tri, triangulation_edge_m=res,
                      mesh_source="WallSet.to_stl (binary STL, float32) read back by WallSet.add_stl (meshio)",
                      facet_angle_rad=alpha, jump_free_limit_rad=math.sqrt(2 * delta0 / r), n_steps=n_steps,
                      path=dict(phi_rad=[float(phis[0]), float(phis[-1])], z_m=[float(zs[0]), float(zs[-1])]),
                      method="quasi-static: radial position solved by bisection so the radial component of the "
                             "summed Hertz forces F=(4/3)Y*sqrt(r)delta^1.5 equals the load at every step",
                      max_contacts_per_step=int(out_m[:, 2].max()), min_contacts_per_step=int(out_m[:, 2].min()))
        suffix = "" if inner else "_outer"
        fa = float(out_a[np.argmax(np.abs(out_m[:, 0] - out_a[:, 0])), 0])
        cases.append(_case(f"stl_wall_edge_continuity{suffix}", "max_force_deviation", "-", 0.0, fdev, 0.01,
                           dict(params, analytic_force_N=fa)))
        cases.append(_case(f"stl_wall_edge_continuity{suffix}_overlap", "max_overlap_deviation", "-", 0.0, ddev,
                           0.01, params))
    return cases


def helicoid_mesh_case(quick=False, seed=7):
    """``helicoid_mesh_force``: analytic flight vs its fine triangulation, Hertz force vectors."""
    r = 0.0009
    Ystar = 1.0e8
    delta0 = 3e-5
    res = 1.0e-4
    turn = 0.25 if quick else 0.5
    pitch = 0.0195
    p = dict(axis_point=np.zeros(3), axis_dir=np.array([0.0, 0.0, 1.0]), pitch=pitch, r_inner=0.0095,
             r_outer=0.0175, thickness=0.005, z_start=0.0, z_end=turn * pitch, handedness=1, phase=0.0, u_dir=None)
    V, Fh = triangulate("helicoid", p, res)
    ws = WallSet()
    wa = ws.add_helicoid(p["axis_point"], p["axis_dir"], pitch, p["r_inner"], p["r_outer"], p["thickness"],
                         p["z_start"], p["z_end"])
    wm = ws.add_mesh(V, Fh, cell_size=5e-4)
    W = ws.compile()
    rng = np.random.default_rng(seed)
    n_pts = 40 if quick else 300
    ov = np.zeros(8)
    nn = np.zeros((8, 3))
    vw = np.zeros((8, 3))
    kk = np.zeros(8, np.int64)
    Vc, _ = triangulate("helicoid", p, 0.002)
    worst = 0.0
    worst_pt = None
    done = 0
    while done < n_pts:
        q = Vc[rng.integers(len(Vc))] + rng.normal(size=3) * 1e-3
        if wall_contacts(W, wa, 0.0, q[0], q[1], q[2], 10 * r, ov, nn, vw, kk) != 1:
            continue
        d = 10 * r - ov[0]
        if d <= 0:
            continue
        q = q + (r - delta0 - d) * nn[0]   # move along the normal: analytic overlap δ0
        na = wall_contacts(W, wa, 0.0, q[0], q[1], q[2], r, ov, nn, vw, kk)
        if na != 1:
            continue
        Fa = hertz_force(Ystar, r, ov[0]) * nn[0]
        nm = wall_contacts(W, wm, 0.0, q[0], q[1], q[2], r, ov, nn, vw, kk)
        Fm = np.zeros(3)
        for i in range(nm):
            Fm += hertz_force(Ystar, r, ov[i]) * nn[i]
        dev = float(np.linalg.norm(Fm - Fa) / np.linalg.norm(Fa))
        if dev >= worst:
            worst, worst_pt = dev, q.tolist()
        done += 1
    return [_case("helicoid_mesh_force", "force_deviation", "-", 0.0, worst, 0.01,
                  dict(helicoid={k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in p.items()},
                       sphere_radius_m=r, Ystar_Pa=Ystar, overlap_m=delta0, triangulation_edge_m=res,
                       n_triangles=int(Fh.shape[0]), n_points=n_pts, seed=seed, worst_point=worst_pt,
                       method="centre placed along the analytic normal at overlap delta0; force vectors "
                              "(4/3)Y*sqrt(r)delta^1.5 n summed over contacts; max |F_mesh-F_ana|/|F_ana|"))]


def _flat_square_mesh(L, n):
    s = np.linspace(0.0, L, n + 1)
    X, Z = np.meshgrid(s, s, indexing="ij")
    V = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], 1)
    idx = np.arange(V.shape[0]).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return V, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def dynamic_flat_mesh_case(t_end=0.04):
    """``stl_wall_dynamic_flat_mesh``: the DEM engine (dem.engine) runs a sphere launched sliding across a
    triangulated square (12 x 12 cells, 288 triangles: it crosses grid edges, diagonals and vertices while it goes
    from sliding to rolling, Hertz-Mindlin with tangential history, gravity) and the same run on the analytic plane;
    measured: max |x_mesh − x_plane| over the trajectory / path length. Identical geometry, so any double contact,
    lost contact or reset of the tangential history at an edge shows up."""
    r = 0.0009
    x0 = np.array([[0.002, r - 2e-6, 0.003]])
    v0 = np.array([[0.3, 0.0, 0.25]])
    dt = 2e-6
    traces = []
    for mesh in (False, True):
        mt = MaterialTable()
        mt.add(Material("particle", 1e7, 0.3, 1560.0))
        mt.add(Material("wall", math.inf, 0.3, 7800.0))
        mt.set_pair(0, 0, restitution=0.5, mu_slide=0.5)
        mt.set_pair(0, 1, restitution=0.5, mu_slide=0.3, mu_roll=0.0)
        ws = WallSet()
        if mesh:
            V, F = _flat_square_mesh(0.02, 12)
            ws.add_mesh(V, F, material=1)
        else:
            ws.add_plane((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), material=1)
        sim = Simulation(DemSetup(materials=mt, dt=dt, particles=Particles(x0.copy(), np.array([r]), 0, v0.copy()),
                                  gravity=(0.0, -9.81, 0.0), walls=ws, contact=ContactModel(rolling="cdt"),
                                  v_max=0.5, progress=False))
        rec = []
        sim.run(t_end, callbacks=[Callback(10, lambda s: rec.append(s.position[0].copy()))])
        traces.append(np.array(rec))
    A, M = traces
    path = float(np.sum(np.linalg.norm(np.diff(A, axis=0), axis=1)))
    dev = float(np.max(np.linalg.norm(A - M, axis=1)) / path)
    return [_case("stl_wall_dynamic_flat_mesh", "max_trajectory_deviation", "-", 0.0, dev, 1e-6,
                  dict(sphere_radius_m=r, x0_m=x0[0].tolist(), v0_m_s=v0[0].tolist(), dt_s=dt, t_end_s=t_end,
                       youngs_Pa=1e7, poisson=0.3, density=1560.0, wall="rigid", restitution=0.5, mu_slide=0.3,
                       mesh="square 0.02 m, 12x12 cells, 288 triangles in y = 0", path_length_m=path,
                       method="dem.engine run on the mesh vs the analytic plane; max |dx| / path length"))]


def run_cases(quick=False):
    """All dem.walls verification cases; the engine-driven ``stl_wall_dynamic_flat_mesh`` only in the full set
    (its first Numba compilation of the engine kernels takes about a minute)."""
    cases = distance_cases(quick) + edge_continuity_cases(quick) + helicoid_mesh_case(quick)
    if not quick:
        cases += dynamic_flat_mesh_case()
    return cases
