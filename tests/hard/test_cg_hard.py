"""Hard cases of the coarse graining: particles on nodes and on the support edge, empty planes, one particle,
Keys at the grid corners. Each asserts a closed-form value, a bound or a clear error."""
import math

import numpy as np
import pytest

from coarse_grain import PlaneGrid, coarse_grain_arrays, interp2d
from coarse_grain.keys import KeysError

DELTA = 2.25e-3
GRID = PlaneGrid(length_x=0.02, length_y=0.01, n_x=15, n_y=7, origin=(0.0, 0.0, 0.15))
M = 4.0e-6


def lucy3d(r, d=DELTA):
    """Eq. 3.7: φ(r) = 105/(16π Δ³) (1 + 3r/Δ)(1 − r/Δ)³ for r ≤ Δ."""
    q = np.asarray(r) / d
    return np.where(q <= 1, 105 / (16 * math.pi * d ** 3) * (1 + 3 * q) * (1 - q) ** 3, 0.0)


def _cg(pos, vel=None, mass=None, radius=None, **kw):
    pos = np.atleast_2d(np.asarray(pos, float))
    n = len(pos)
    vel = np.zeros((n, 3)) if vel is None else np.atleast_2d(vel)
    mass = np.full(n, M) if mass is None else np.asarray(mass, float)
    radius = np.full(n, 5e-4) if radius is None else np.asarray(radius, float)
    return coarse_grain_arrays(GRID, pos, vel, mass, radius, kernel="lucy", width=DELTA, **kw)


def test_particle_exactly_on_a_node_gives_the_kernel_peak():
    i, k = 7, 3
    p = [GRID.x[i], GRID.y[k], GRID.z_plane]
    f = _cg(p)
    rho = f.mass_density[0]
    assert np.all(np.isfinite(rho))
    assert rho[k, i] == pytest.approx(M * lucy3d(0.0), rel=1e-12)
    assert rho[k, i + 1] == pytest.approx(M * lucy3d(GRID.dx), rel=1e-12)   # neighbour node at distance dx
    assert rho.max() == rho[k, i]


def test_particle_on_the_support_edge_contributes_nothing_and_just_inside_is_tiny():
    i, k = 7, 3
    edge = [GRID.x[i], GRID.y[k], GRID.z_plane + DELTA]                      # distance exactly Δ from the plane
    f = _cg(edge)
    assert np.all(f.mass_density == 0) and np.all(np.isfinite(f.momentum_density))
    inside = [GRID.x[i], GRID.y[k], GRID.z_plane + DELTA * (1 - 1e-6)]
    g = _cg(inside)
    assert 0 < g.mass_density[0, k, i] <= M * lucy3d(DELTA * (1 - 1e-6)) * (1 + 1e-9)


def test_empty_plane_is_zero_and_fully_masked():
    far = [0.0, 0.0, GRID.z_plane + 10 * DELTA]                              # nothing within reach
    f = _cg(far, vel=[[1.0, 2.0, 3.0]])
    v, mask = f.velocity(threshold=1.0)
    assert np.all(f.mass_density == 0) and np.all(v == 0) and not mask.any()
    assert np.all(np.isfinite(v))


def test_one_particle_velocity_is_exact_where_unmasked():
    u = np.array([[0.01, -0.02, 0.05]])
    f = _cg([GRID.x[5] + 1e-4, GRID.y[2], GRID.z_plane + 3e-4], vel=u)
    v, mask = f.velocity(threshold=1e-9)
    assert mask.any()
    np.testing.assert_allclose(v[mask], np.broadcast_to(u, v[mask].shape), rtol=1e-12)
    assert np.all(v[~mask] == 0)


def test_non_finite_particle_data_is_refused():
    with pytest.raises(ValueError):
        _cg([GRID.x[5], GRID.y[2], GRID.z_plane], vel=[[np.nan, 0.0, 0.0]])


def test_keys_is_exact_for_quadratics_at_the_four_corners():
    x = np.linspace(0.0, 1.0, 6)
    y = np.linspace(-1.0, 1.0, 5)
    X, Y = np.meshgrid(x, y)
    f = lambda a, b: 1 + 2 * a - 3 * b + 0.5 * a * a - a * b + 2 * b * b
    corners = np.array([[x[0], y[0]], [x[-1], y[0]], [x[0], y[-1]], [x[-1], y[-1]],
                        [x[0] + 1e-3, y[0] + 1e-3], [x[-1] - 1e-3, y[-1] - 1e-3]])
    got = interp2d(x, y, f(X, Y), corners)
    np.testing.assert_allclose(got, f(corners[:, 0], corners[:, 1]), rtol=1e-12, atol=1e-12)


def test_keys_outside_the_grid_is_a_clear_error():
    x = np.linspace(0.0, 1.0, 6)
    y = np.linspace(0.0, 1.0, 6)
    with pytest.raises(KeysError):
        interp2d(x, y, np.zeros((6, 6)), np.array([[1.2, 0.5]]))
