"""The stage's harmonic phase average on particles with a known rotating v_z pattern plus noise."""
import math

import numpy as np
import pytest

from coarse_grain.keys import InletInterpolator
from coarse_grain.inlet import inlet_fields_from_snapshots
from coarse_grain.settings import CGSettings, SettingsError

RPM = 48.0
OMEGA = RPM * 2 * math.pi / 60
T = 2 * math.pi / OMEGA
L = 0.03          # CG square side, m
V0, A = 0.01, 0.004   # mean and first-harmonic amplitude of v_z, m/s


def phase_of(x):
    """Phase φ(x) of the pattern: it travels across the width (the 'snake'), φ = π x / L."""
    return math.pi * x / L


def snapshots(amplitude, n_periods=4, dt=0.01, n=3000, seed=1, noise=0.004):
    """Fresh random particles in a slab around z = 0 at every snapshot (independent samples), with
    v_z = V0 + amplitude cos(ω t − φ(x)) + noise."""
    rng = np.random.default_rng(seed)
    radius = 1e-3
    for k in range(int(round(n_periods * T / dt))):
        t = k * dt
        pos = np.c_[rng.uniform(-0.6 * L, 0.6 * L, n), rng.uniform(-0.6 * L, 0.6 * L, n),
                    rng.uniform(-3e-3, 3e-3, n)]
        vel = np.zeros((n, 3))
        vel[:, 2] = V0 + amplitude * np.cos(OMEGA * t - phase_of(pos[:, 0])) + noise * rng.normal(size=n)
        rad = np.full(n, radius)
        yield t, {"position": pos, "velocity": vel, "radius": rad, "mass": 1560 * 4 / 3 * math.pi * rad ** 3}


def settings(**kw):
    base = dict(plane_z=0.0, grid_length=L, n_x=9, n_y=7, width=4e-3, chamber_width=None, omega=OMEGA,
                n_periods=4, harmonics=2, mask_density=10.0)
    base.update(kw)
    return CGSettings(**base).validate()


@pytest.fixture(scope="module")
def with_signal():
    return inlet_fields_from_snapshots(settings(), snapshots(A), t_ref=0.0)[0]


def test_rotating_pattern_amplitude_and_phase_are_recovered_within_their_intervals(with_signal):
    h = with_signal.harmonic
    a1, b1 = h.velocity[1, ..., 2], h.velocity[2, ..., 2]
    amp = np.hypot(a1, b1)
    phase = np.arctan2(b1, a1)
    x = with_signal.x[None, :]
    truth = phase_of(x) + 0 * phase
    # the kernel averages cos(ωt − πx/L) over its support: amplitude × (a smoothing factor close to 1)
    assert np.median(amp) == pytest.approx(A, rel=0.1)
    dphi = np.angle(np.exp(1j * (phase - truth)))
    hw = 2.36 * np.hypot(h.velocity_stderr[1, ..., 2], h.velocity_stderr[2, ..., 2]) / amp   # t_7, 95 %
    assert np.mean(np.abs(dphi) <= hw) >= 0.85
    assert h.velocity_resolved[..., 2].all()
    # the mean is V0 everywhere
    assert np.allclose(h.velocity[0, ..., 2], V0, rtol=0.05)


def test_without_a_pattern_nothing_is_resolved():
    f = inlet_fields_from_snapshots(settings(), snapshots(0.0, seed=2), t_ref=0.0)[0]
    assert f.harmonic.velocity_resolved[..., 2].mean() <= 0.05


def test_fem_interpolator_evaluates_the_fit_at_any_time(with_signal):
    interp = InletInterpolator(with_signal, outside="clamp")
    pts = np.array([[0.0, 0.0], [0.006, -0.003]])
    for t in (0.0, 0.1234, 1.0 + 1e-3, 7.7):
        vz = interp.velocity(pts, t)[:, 2]
        want = V0 + A * np.cos(OMEGA * t - phase_of(pts[:, 0]))
        np.testing.assert_allclose(vz, want, atol=0.25 * A)
    assert interp.mask(pts, 0.5).all()


def test_bins_remain_available_and_agree_on_the_mean(with_signal):
    f = inlet_fields_from_snapshots(settings(phase_method="bins"), snapshots(A), t_ref=0.0)[0]
    assert f.phase_method == "bins" and f.harmonic is None
    m_bins = f.velocity[..., 2].mean(axis=0)
    m_harm = with_signal.velocity[..., 2].mean(axis=0)
    assert np.abs(m_bins - m_harm).max() < 0.1 * V0


def test_a_window_shorter_than_the_data_needs_is_refused():
    with pytest.raises(SettingsError, match="n_periods = 4"):
        inlet_fields_from_snapshots(settings(), snapshots(A, n_periods=3), t_ref=0.0)


def test_a_version_1_inlet_file_is_refused_with_the_remedy(tmp_path):
    from pipeline.contracts.common import ContractError, atomic_h5
    from pipeline.contracts.inlet_fields import FORMAT, read_inlet_fields

    with atomic_h5(tmp_path / "old.h5", FORMAT, 1, "", {"z_plane": 0.0}) as f:
        f.create_dataset("x", data=np.zeros(3))
    with pytest.raises(ContractError, match="rerun `rollcomp cg`"):
        read_inlet_fields(tmp_path / "old.h5")
