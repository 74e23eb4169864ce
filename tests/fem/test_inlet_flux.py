"""FEM inlet flux: the feed of one CG-like inlet field must not depend on the FEM mesh.

The prescribed volume rate is the field's own integral Q = ∫ u_z dA over the FEM inlet section (|x| ≤ w_R/2,
|y| ≤ h_in), whatever the nodal sampling of the mesh.  The field is given on a CG-like grid with a zero-velocity
patch and steep edges and reaches the FEM through the Keys transfer (InletInterpolator), as in the pipeline.
References: (1) a tensor quadratic field, which Keys' transfer reproduces exactly, so Q is known in closed form;
(2) the same field with a masked (zero) patch: Q from an independent fine midpoint rule of the interpolant.
"""
import h5py  # noqa: F401  -- before dolfinx
import types

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from coarse_grain.keys import InletInterpolator  # noqa: E402
from fem.dpc import load_table  # noqa: E402
from fem.flow import FlowSettings, NipFlow  # noqa: E402
from fem.flow.inlet import inlet_quadrature  # noqa: E402
from meshes.nip_mesh import NipGeometry, NipMeshParams, build_nip_mesh  # noqa: E402

# quick-scene geometry (scenes/b050h_quick.yaml, at its former gap_fem 3.2 mm; inlet in the 6 cm chamber, h_in = 3 cm)
GEO = NipGeometry(d_roll=0.1, w_roll=0.038, gap=0.0032, w_chamber=0.06, z_in=0.0585, z_gap=0.11681)
U0, A, B = 0.012, 0.03, 0.045          # m/s, m, m: u_z = U0 (1 − (x/A)²)(1 − (y/B)²)
HX, HY = 0.5 * GEO.w_roll, 0.5 * GEO.w_chamber
# the FEM meshes of the accuracy-cost study: h = 4, 2.86, 2 mm (n_y from h_gap = h/2 over the gap), Q1 velocity
# as in the quick scene (fem.velocity_degree: 1)
MESHES = [NipMeshParams(n_z=15, n_y=2, n_x=10), NipMeshParams(n_z=21, n_y=3, n_x=14),
          NipMeshParams(n_z=30, n_y=4, n_x=19)]


def _fields(patch: bool):
    x = np.linspace(-0.0215, 0.0215, 41)
    y = np.linspace(-0.0315, 0.0315, 43)
    X, Y = np.meshgrid(x, y, indexing="xy")
    vz = U0 * (1 - (X / A) ** 2) * (1 - (Y / B) ** 2)
    mask = np.ones_like(vz, bool)
    if patch:   # a CG-like zero-velocity patch with steep edges (an empty region of the CG square)
        sel = (np.abs(X + 0.004) < 0.006) & (np.abs(Y - 0.008) < 0.009)
        vz[sel] = 0.0
        mask[sel] = False
    vel = np.zeros((2,) + vz.shape + (3,))
    vel[..., 2] = vz
    vel[..., 0] = 1e-3 * np.sin(X / 0.01)            # lateral components (removed on the wall nodes)
    return types.SimpleNamespace(x=x, y=y, phase_times=np.array([0.0, 0.5]), period=1.0, velocity=vel,
                                 mass_density=np.full(vel.shape[:3], 400.0), mask=np.stack([mask, mask]))


def _callable(fields):
    interp = InletInterpolator(fields, outside="raise")
    return lambda p, t: interp.velocity(np.asarray(p, float)[:, :2], t), interp


def _midpoint(interp, n=(380, 600)):
    xs = (np.arange(n[0]) + 0.5) / n[0] * 2 * HX - HX
    ys = (np.arange(n[1]) + 0.5) / n[1] * 2 * HY - HY
    X, Y = np.meshgrid(xs, ys)
    vz = interp.velocity(np.column_stack([X.ravel(), Y.ravel()]), 0.0)[:, 2]
    return float(np.sum(vz) * (2 * HX) * (2 * HY) / (n[0] * n[1]))


def _fem_rates(inlet):
    out = []
    for mp in MESHES:
        mesh, ft = build_nip_mesh(GEO, mp)
        fl = NipFlow(mesh, ft, GEO, FlowSettings(dt=0.05), load_table(), inlet)
        out.append((fl.inlet.rate(0.0), fl.inlet.flux_nodal))
    return np.array(out)


def test_quadrature_integrates_bilinear_exactly():
    # two affine quadrilaterals and a triangle; u = 1 + 2x + 3y + 4xy integrated in closed form
    quads = np.array([[[0, 0, 0], [0.01, 0, 0], [0, 0.02, 0], [0.01, 0.02, 0]],
                      [[0.01, 0, 0], [0.03, 0, 0], [0.01, 0.02, 0], [0.03, 0.02, 0]]], float)
    p, w = inlet_quadrature(quads, 0.03, 0.02)
    u = 1 + 2 * p[:, 0] + 3 * p[:, 1] + 4 * p[:, 0] * p[:, 1]
    a, b = 0.03, 0.02
    exact = a * b + a ** 2 * b + 1.5 * a * b ** 2 + a ** 2 * b ** 2
    assert np.isclose(w.sum(), a * b, rtol=1e-13) and np.isclose(np.dot(w, u), exact, rtol=1e-12)
    tri = np.array([[[0, 0, 0], [0.02, 0, 0], [0, 0.01, 0]]], float)
    p, w = inlet_quadrature(tri, 0.02, 0.01)
    assert np.isclose(w.sum(), 1e-4, rtol=1e-13)
    assert np.isclose(np.dot(w, p[:, 0]), 1e-4 * 0.02 / 3, rtol=1e-12)   # ∫ x dA = A x̄


@pytest.mark.parametrize("patch", [False, True])
def test_inlet_flux_is_the_fields_integral_on_every_mesh(patch):
    inlet, interp = _callable(_fields(patch))
    if patch:
        q_ref = _midpoint(interp)
    else:   # closed form of ∫∫ U0 (1 − x²/A²)(1 − y²/B²) over the inlet rectangle (Keys is exact for quadratics)
        q_ref = U0 * (2 * HX - 2 * HX ** 3 / (3 * A ** 2)) * (2 * HY - 2 * HY ** 3 / (3 * B ** 2))
        assert np.isclose(_midpoint(interp), q_ref, rtol=1e-4)
    rates = _fem_rates(inlet)
    q_fem, q_nodal = rates[:, 0], rates[:, 1]
    # the FEM feed is the field's integral on all three meshes (1e-3: the quadrature of the Keys cubic)
    assert np.allclose(q_fem, q_ref, rtol=1e-3), (q_fem, q_ref)
    # and the test is not vacuous: the nodal sampling of these coarse Q1 inlet rows alone (the feed before the fix)
    # misses Q, differently on each mesh (measured: −9/−4/−2 % smooth, −19/−5/−11 % with the patch)
    assert np.max(np.abs(q_nodal / q_ref - 1)) > 0.02, q_nodal / q_ref


def _solve_first(inlet, components):
    mesh, ft = build_nip_mesh(GEO, MESHES[0])
    fl = NipFlow(mesh, ft, GEO, FlowSettings(dt=0.05, inlet_components=components),
                 load_table(), inlet)
    fl.initialise(0.0)
    return fl


def test_axial_inlet_prescribes_only_u_z():
    """``inlet_components="axial"`` (the default of the scenes, thesis fig. 3.12): the feed is still the field's
    integral, u_z on the inlet nodes is the prescribed one, and the field's lateral components have no effect on
    the solution; with ``"all"`` they do (the check is not vacuous)."""
    fields = _fields(True)
    inlet, interp = _callable(fields)
    flat = types.SimpleNamespace(**vars(fields))
    flat.velocity = fields.velocity.copy()
    flat.velocity[..., :2] = 0.0
    inlet_flat, _ = _callable(flat)
    ax, ax_flat = _solve_first(inlet, "axial"), _solve_first(inlet_flat, "axial")
    q_ref = _midpoint(interp)
    assert np.isclose(ax.inlet.rate(0.0), q_ref, rtol=1e-3)
    uz_in = ax.u.x.array.reshape(-1, 3)[ax.inlet.dofs, 2]
    assert np.allclose(uz_in, ax.inlet.u_in_z.x.array[ax.inlet._zdofs], rtol=0, atol=1e-12)
    scale = np.max(np.abs(ax.u.x.array))
    assert np.max(np.abs(ax.u.x.array - ax_flat.u.x.array)) <= 1e-8 * scale
    full = _solve_first(inlet, "all")
    assert np.max(np.abs(full.u.x.array - ax.u.x.array)) > 1e-3 * scale
