"""Keys transfer and phase averaging beyond the verification cases: rules, edges, errors."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from coarse_grain.keys import InletInterpolator, KeysError, interp1d, interp2d, keys_kernel
from coarse_grain.phase import PhaseError, phase_average, phase_weights


def test_keys_kernel_values_eq_3_14():
    assert keys_kernel(0.0) == 1.0 and keys_kernel(1.0) == 0.0 and keys_kernel(2.0) == 0.0
    assert keys_kernel(0.5) == pytest.approx(1.5 * 0.125 - 2.5 * 0.25 + 1)
    assert keys_kernel(-1.5) == pytest.approx(-0.5 * 1.5**3 + 2.5 * 1.5**2 - 4 * 1.5 + 2)
    assert keys_kernel(2.5) == 0.0


def test_keys_1d_quadratic_exact_at_edges_but_not_cubic():
    x = np.linspace(0.0, 1.0, 6)
    q = np.linspace(0.0, 1.0, 301)
    assert np.allclose(interp1d(x, 2 - x + 3 * x**2, q), 2 - q + 3 * q**2, atol=1e-13)
    # a cubic is not reproduced (third order, not fourth): the error is O(h^3), not round-off
    assert np.abs(interp1d(x, x**3, q) - q**3).max() > 1e-6


def test_keys_outside_points():
    x = np.linspace(0, 1, 5)
    with pytest.raises(KeysError, match="outside the grid"):
        interp2d(x, x, np.zeros((5, 5)), [[1.1, 0.5]])
    v = interp2d(x, x, np.add.outer(x, x), [[1.5, 0.5]], outside="clamp")
    assert v[0] == pytest.approx(1.5)
    with pytest.raises(KeysError, match="at least 3"):
        interp1d([0, 1], [0, 1], [0.5])


def _fields(nt=10, T=1.25):
    x = np.linspace(-0.02, 0.02, 9); y = np.linspace(-0.01, 0.015, 6)
    ph = np.arange(nt) * T / nt
    X, Y = np.meshgrid(x, y)
    vel = np.zeros((nt, 6, 9, 3))
    for k in range(nt):
        vel[k, ..., 2] = 0.01 + X * (1 + k) + Y**2 * 10
    mask = np.ones((nt, 6, 9), bool)
    return SimpleNamespace(x=x, y=y, phase_times=ph, period=T, velocity=vel,
                           mass_density=np.full((nt, 6, 9), 900.0), mask=mask)


def test_inlet_interpolator_periodic_and_linear_in_time():
    f = _fields()
    it = InletInterpolator(f)
    pts = np.array([[0.003, 0.002], [-0.02, -0.01], [0.02, 0.015]])
    exact = lambda k: 0.01 + pts[:, 0] * (1 + k) + pts[:, 1] ** 2 * 10
    assert np.allclose(it.velocity(pts, 0.125 * 3)[:, 2], exact(3), atol=1e-14)
    assert np.allclose(it.velocity(pts, 0.125 * 3 + 7 * 1.25)[:, 2], exact(3), atol=1e-12)  # periodic
    assert np.allclose(it.velocity(pts, 0.125 * 3.25)[:, 2], 0.75 * exact(3) + 0.25 * exact(4), atol=1e-14)
    # wrap from the last phase snapshot back to the first
    assert np.allclose(it.velocity(pts, 0.125 * 9.5)[:, 2], 0.5 * exact(9) + 0.5 * exact(0), atol=1e-14)
    assert it.velocity(pts, 0.1).shape == (3, 3)
    assert np.allclose(it.mass_density(pts, 0.3), 900.0)


def test_inlet_interpolator_mask_stencil():
    f = _fields()
    f.mask[:, 0, 0] = False
    it = InletInterpolator(f)
    m = it.mask(np.array([[-0.02, -0.01], [0.0, 0.0], [0.015, 0.01]]), 0.0)
    assert m.tolist() == [False, True, True]


def test_phase_weights_linear_and_nearest():
    idx, w = phase_weights([0.0, 0.35, 0.95, 1.0], period=1.0, n_bins=4, t_ref=0.0)
    assert idx.tolist() == [[0, 1], [1, 2], [3, 0], [0, 1]]
    assert np.allclose(w, [[1, 0], [0.6, 0.4], [0.2, 0.8], [1, 0]])
    idx, w = phase_weights([0.35, 0.4], period=1.0, n_bins=4, t_ref=0.0, rule="nearest")
    assert idx[:, 0].tolist() == [1, 2] and np.all(w[:, 0] == 1)


def test_on_grid_phase_average_is_eq_3_11_mean():
    rng = np.random.default_rng(0)
    T, nb, N = 1.25, 5, 3
    t = 10.0 + np.arange(nb * N) * T / nb
    rho = np.full((t.size, 2, 2), 800.0)
    p = rng.normal(size=(t.size, 2, 2, 3))
    pa = phase_average(t, rho, p, period=T, threshold=1.0)
    assert pa.n_periods == N and pa.mask.all()
    assert np.allclose(pa.velocity[2], (p[2] + p[7] + p[12]) / 3 / 800.0)
    assert pa.phase_times[1] == pytest.approx(0.25)


def test_phase_average_errors():
    t = np.arange(10) * 0.1
    rho = np.ones((10, 1, 1)); p = np.zeros((10, 1, 1, 3))
    with pytest.raises(PhaseError, match="n_periods=3"):
        phase_average(t, rho, p, period=0.5, threshold=0.5, n_periods=3)
    with pytest.raises(PhaseError, match="received no snapshot"):
        phase_average(t, rho, p, period=0.5, threshold=0.5, n_bins=20)
    with pytest.raises(PhaseError, match="period"):
        phase_average(t, rho, p, period=-1.0, threshold=0.5)


def test_phase_origin_separate_from_window_start():
    """A window starting 0.37 T after the phase origin gives the same phase bins as one starting at it: the phase
    of every snapshot is measured from t_ref, the window [t_start, t_start + N T) only selects snapshots."""
    T, nb, N = 1.0, 20, 2
    dt = T / nb
    t = np.arange(0.0, 4.0 * T, dt)
    f = np.sin(2 * np.pi * t / T)[:, None] + 2.0                      # mass density, periodic with origin 0
    p = np.repeat((f * np.cos(2 * np.pi * t / T)[:, None])[:, :, None], 3, axis=2)
    ref = phase_average(t, f, p, period=T, threshold=0.0, n_bins=nb, n_periods=N, t_ref=0.0)
    late = phase_average(t, f, p, period=T, threshold=0.0, n_bins=nb, n_periods=N, t_ref=0.0, t_start=0.35 * T)
    assert np.allclose(late.mass_density, ref.mass_density, atol=1e-12)
    assert np.allclose(late.mass_density[:, 0], np.sin(2 * np.pi * np.arange(nb) / nb) + 2.0, atol=1e-12)
    with pytest.raises(PhaseError, match="t_start"):
        phase_average(t, f, p, period=T, threshold=0.0, n_bins=nb, n_periods=4, t_ref=0.0, t_start=0.35 * T)
