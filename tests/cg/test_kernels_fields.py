"""Numba binning against a brute-force NumPy evaluation of the kernel sums; kernel and field errors."""
import math

import numpy as np
import pytest

from coarse_grain.fields import FieldError, coarse_grain, coarse_grain_arrays, velocity_from_densities
from coarse_grain.grid import PlaneGrid
from coarse_grain.kernels import KERNELS, KernelError, normalisation, weight


def _random(n=60, seed=1):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.005, 0.005, (n, 3)), rng.normal(size=(n, 3)), rng.uniform(1, 2, n),
            rng.uniform(1e-4, 2e-4, n))


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("mode", ["plane", "slab"])
def test_binning_matches_bruteforce_sum(kernel, mode):
    pos, vel, m, r = _random()
    W, h = 0.003, 0.004
    g = PlaneGrid(0.012, 0.01, 11, 8, origin=(0.0005, -0.0003, 0.0002))
    f = coarse_grain_arrays(g, pos, vel, m, r, width=W, kernel=kernel, mode=mode, slab_thickness=h)
    nodes = g.node_positions().reshape(-1, 3)
    d = nodes[:, None, :] - pos[None]
    if mode == "plane":
        phi = weight(kernel, np.linalg.norm(d, axis=2), W, 3)
    else:
        phi = weight(kernel, np.linalg.norm(d[..., :2], axis=2), W, 2) * (np.abs(d[..., 2]) <= h / 2) / h
    assert np.allclose(f.mass_density[0].ravel(), phi @ m, rtol=1e-12, atol=0)
    assert np.allclose(f.momentum_density[0].reshape(-1, 3), phi @ (m[:, None] * vel), rtol=1e-12, atol=1e-9)
    assert np.allclose(f.volume_fraction[0].ravel(), phi @ (4 / 3 * math.pi * r**3), rtol=1e-12, atol=0)
    assert np.array_equal(f.count[0].ravel(), (phi > 0).sum(axis=1))


def test_tilted_plane_uses_plane_frame_but_world_vectors():
    pos, vel, m, r = _random(seed=4)
    e1 = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    e2 = np.array([0.0, 0.0, 1.0])
    g = PlaneGrid(0.01, 0.01, 7, 9, origin=(0.0, 0.0, 0.0), e1=tuple(e1), e2=tuple(e2))
    f = coarse_grain_arrays(g, pos, vel, m, r, width=0.003)
    nodes = g.node_positions().reshape(-1, 3)
    phi = weight("lucy", np.linalg.norm(nodes[:, None] - pos[None], axis=2), 0.003, 3)
    assert np.allclose(f.momentum_density[0].reshape(-1, 3), phi @ (m[:, None] * vel), rtol=1e-12, atol=1e-9)


def test_parallel_chunks_equal_single_snapshots():
    pos, vel, m, r = _random(seed=2)
    g = PlaneGrid(0.01, 0.01, 9, 9, origin=(0, 0, 0))
    snaps = [(k, {"position": pos + [0, 0, 1e-4 * k], "velocity": vel, "mass": m, "radius": r}) for k in range(7)]
    a = coarse_grain(g, snaps, width=0.003, chunk=3)
    for k in range(7):
        b = coarse_grain(g, [snaps[k]], width=0.003)
        assert np.array_equal(a.mass_density[k], b.mass_density[0])


def test_bad_inputs_raise_named_errors():
    pos, vel, m, r = _random()
    g = PlaneGrid(0.01, 0.01, 9, 9, origin=(0, 0, 0))
    with pytest.raises(KernelError, match="kernel='wendland'"):
        coarse_grain_arrays(g, pos, vel, m, r, width=0.003, kernel="wendland")
    with pytest.raises(FieldError, match="width"):
        coarse_grain_arrays(g, pos, vel, m, r, width=-1.0)
    with pytest.raises(FieldError, match="mode"):
        coarse_grain_arrays(g, pos, vel, m, r, width=0.003, mode="line")
    bad = pos.copy(); bad[0] = [0, 0, np.nan]
    with pytest.raises(FieldError, match="NaN"):
        coarse_grain_arrays(g, bad, vel, m, r, width=0.003)
    with pytest.raises(FieldError, match="threshold"):
        velocity_from_densities(np.ones(3), np.ones((3, 3)), -1.0)
    with pytest.raises(KernelError, match="dim"):
        normalisation("lucy", 4)


def test_velocity_masked_to_zero_never_nan():
    rho = np.array([0.0, 1e-30, 5.0, 100.0])
    p = np.ones((4, 3))
    v, mask = velocity_from_densities(rho, p, 10.0)
    assert mask.tolist() == [False, False, False, True]
    assert np.all(np.isfinite(v)) and np.all(v[:3] == 0) and np.allclose(v[3], 0.01)
