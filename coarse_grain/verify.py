"""Physics checks of the coarse-graining stage (``rollcomp verify cg``).

Each case compares a computed quantity with a closed form or an independent count and returns the
verification dict of docs/verification.md. ``expected`` never comes from a previous run.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate

from .fields import coarse_grain, velocity_from_densities
from .grid import PlaneGrid, thesis_grid
from .keys import interp2d
from .kernels import lucy_moment, normalisation, weight
from pipeline.verification import Case, Catalogue

from .harmonic import harmonic_fit
from .inlet import inlet_fields_from_snapshots
from .phase import phase_average
from .settings import CGSettings

__all__ = ["run_cases", "CASES", "CATALOGUE"]

CATALOGUE = Catalogue(__name__, [
    Case("lucy_integral_1d", "kernel_integral", 1e-10, "unit integral of the kernel (adaptive quadrature), 1-D"),
    Case("lucy_integral_2d", "kernel_integral", 1e-10, "unit integral of the kernel, 2-D"),
    Case("lucy_integral_3d", "kernel_integral", 1e-10, "unit integral of the kernel, 3-D (eq. 3.10)"),
    Case("lucy_peak_3d", "kernel_peak", 1e-12, "closed form 105 / (16 pi Delta^3)"),
    Case("lucy_second_moment_3d", "second_moment", 1e-10, "closed form Delta^2 / 4 (3-D)"),
    Case("gauss_integral_3d", "kernel_integral", 1e-10, "unit integral of the Gauss kernel, 3-D"),
    Case("heaviside_integral_3d", "kernel_integral", 1e-10, "unit integral of the Heaviside kernel, 3-D"),
    Case("lattice_density", "cell_mean_density", 1e-10, "simple cubic lattice: m / a^3 (cell mean)"),
    Case("lattice_density_point_deviation", "max_point_density", 2e-3, "m / a^3 pointwise (reported: a finite "
         "kernel's lattice sum varies at O(1e-3))"),
    Case("uniform_velocity", "max_relative_velocity_error", 1e-12, "the uniform particle velocity (0 where "
         "masked)"),
    Case("plane_flux_vs_crossings", "mass_flow_rate", 0.02, "mass counted crossing the plane"),
    Case("keys_quadratic_exact", "max_relative_error", 1e-12, "Keys cubic convolution is exact for a quadratic "
         "(eq. 3.14)"),
    Case("keys_convergence_order", "observed_order", 0.1, "third order of Keys' interpolation (eq. 3.14)"),
    Case("phase_average_synthetic", "error_decay_exponent", 0.1, "N^-1/2 decay of the phase-average error "
         "(eq. 3.11)"),
    Case("phase_average_offgrid_linear", "max_error_over_bound", 1.0, "bound |f''| delta^2 / 2 of the linear "
         "phase rule off the phase grid"),
    Case("harmonic_interval_coverage", "coverage_95", 0.05, "nominal 95 % of the jackknife intervals of the first "
         "harmonic, Monte-Carlo over draws of a known signal in AR(1) noise (absolute)"),
    Case("harmonic_false_positive_rate", "false_positive_rate", 0.04, "the test's level alpha = 0.05 on "
         "noise-only series (absolute)"),
    Case("harmonic_rotating_pattern", "first_harmonic_amplitude", 0.1, "the amplitude of a v_z pattern "
         "travelling across the grid, recovered from particles by CG and the harmonic fit"),
])

THESIS_WIDTH = 2.25e-3  # Δ = 2.5 r_P, r_P = 0.9 mm


_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


# -- kernels ----------------------------------------------------------------------------------------
def _radial_integral(kernel, dim, width, power=0):
    ang = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dim]
    f = lambda r: ang * r ** (dim - 1 + power) * float(weight(kernel, r, width, dim))
    val, _ = integrate.quad(f, 0.0, width, epsabs=0.0, epsrel=1e-13, limit=200)
    return val


def case_kernel_integral(dim, kernel="lucy", width=THESIS_WIDTH):
    measured = _radial_integral(kernel, dim, width)
    return _case(f"{kernel}_integral_{dim}d", "kernel_integral", "1", 1.0, measured, 1e-10,
                 {"kernel": kernel, "dim": dim, "width_m": width,
                  "method": "adaptive Gauss-Kronrod of the radial integral of kernels.weight"})


def case_lucy_peak(width=THESIS_WIDTH):
    expected = 105.0 / (16.0 * math.pi * width**3)
    return _case("lucy_peak_3d", "kernel_peak", "1/m^3", expected, float(weight("lucy", 0.0, width, 3)), 1e-12,
                 {"width_m": width, "closed_form": "105/(16 pi Delta^3)"})


def case_lucy_second_moment(dim=3, width=THESIS_WIDTH):
    expected = lucy_moment(2, dim) * width**2  # = Δ²/4 in 3-D
    measured = _radial_integral("lucy", dim, width, power=2)
    return _case(f"lucy_second_moment_{dim}d", "second_moment", "m^2", expected, measured, 1e-10,
                 {"width_m": width, "dim": dim,
                  "closed_form": "angular * C_d * Delta^2 * [B(d+2,4) + 3 B(d+3,4)] (Delta^2/4 in 3-D)"})


# -- lattice ----------------------------------------------------------------------------------------
def _lattice_fields(a, m, ratio, n):
    """CG density of a simple cubic lattice (spacing a, mass m) sampled on n³ points of one cell."""
    l = (n + 1) * a / n
    c = -0.5 * l + a / n
    grid = PlaneGrid(l, l, n, n, origin=(-c, -c, 0.0))  # nodes at 0, a/n, …, (n−1)a/n
    k = int(math.ceil(ratio)) + 1
    ii = np.arange(-k, k + 2)
    P = np.array(np.meshgrid(ii, ii, ii, indexing="ij")).reshape(3, -1).T * a
    snaps = []
    for s in range(n):  # plane z = s a/n ↔ lattice shifted by −s a/n
        Q = P.copy()
        Q[:, 2] -= s * a / n
        snaps.append((s, {"position": Q, "velocity": np.zeros_like(Q), "mass": np.full(len(Q), m),
                          "radius": np.full(len(Q), 0.25 * a)}))
    return coarse_grain(grid, snaps, kernel="lucy", width=ratio * a).mass_density


def case_lattice_density(quick=False):
    a, m, ratio, n = 1.0e-3, 1.0e-6, 2.5, 64
    rho = _lattice_fields(a, m, ratio, n)
    expected = m / a**3
    return _case("lattice_density", "cell_mean_density", "kg/m^3", expected, rho.mean(), 1e-10,
                 {"spacing_m": a, "mass_kg": m, "width_over_spacing": ratio, "samples_per_cell_edge": n,
                  "kernel": "lucy", "mode": "plane",
                  "note": "uniform n^3 samples of a periodic field: the aliasing error decays like (2 pi n Delta/a)^-5"})


def case_lattice_point_deviation(quick=False):
    a, m, ratio, n = 1.0e-3, 1.0e-6, 2.5, 16
    rho = _lattice_fields(a, m, ratio, n)
    expected = m / a**3
    i = np.unravel_index(np.argmax(np.abs(rho - expected)), rho.shape)
    return _case("lattice_density_point_deviation", "max_point_density", "kg/m^3", expected, rho[i], 2e-3,
                 {"spacing_m": a, "mass_kg": m, "width_over_spacing": ratio, "samples_per_cell_edge": n,
                  "note": "reported: the lattice sum of a finite-width kernel is not constant in space; "
                          "O(1e-3) at Delta = 2.5 a is expected, not a bug"})


# -- uniform velocity ---------------------------------------------------------------------------------
def case_uniform_velocity(quick=False):
    rng = np.random.default_rng(7)
    grid = thesis_grid(0.15)
    n = 4000
    r = rng.uniform(0.0, 0.021, n) ** 0.5 * 0.021 ** 0.5  # denser core, thin edge → masked nodes exist
    th = rng.uniform(0, 2 * math.pi, n)
    pos = np.c_[r * np.cos(th), r * np.sin(th), rng.uniform(0.15 - 0.004, 0.15 + 0.004, n)]
    v0 = np.array([0.0031, -0.0047, 0.0123])
    rad = rng.uniform(0.81e-3, 0.99e-3, n)
    mass = 1560.0 * 4.0 / 3.0 * math.pi * rad**3
    f = coarse_grain(grid, [(0.0, {"position": pos, "velocity": np.tile(v0, (n, 1)), "mass": mass,
                                   "radius": rad})], width=THESIS_WIDTH)
    thr = 50.0
    vel, mask = f.velocity(thr)
    dev = np.linalg.norm(vel[mask] - v0, axis=1).max() / np.linalg.norm(v0)
    zero_where_masked = bool(np.all(vel[~mask] == 0.0))
    return _case("uniform_velocity", "max_relative_velocity_error", "1", 0.0, dev, 1e-12 if zero_where_masked else -1,
                 {"velocity_m_s": v0.tolist(), "n_particles": n, "mask_threshold_kg_m3": thr,
                  "valid_nodes": int(mask.sum()), "masked_nodes": int((~mask).sum()),
                  "velocity_zero_where_masked": zero_where_masked, "width_m": THESIS_WIDTH})


# -- flux -------------------------------------------------------------------------------------------
def case_plane_flux(quick=False):
    """∫∫ p̄_z dA on the plane, time-averaged, against the mass counted crossing the plane."""
    rng = np.random.default_rng(11)
    zp, W = 0.15, THESIS_WIDTH
    grid = thesis_grid(zp)
    dt, n_int = 0.01, (250 if quick else 625)
    T = dt * n_int
    vz_min, vz_max = 0.005, 0.015
    L = vz_max * T + 2 * W
    n = int((1500 if quick else 3000) * L / 0.0985)
    R = np.sqrt(rng.uniform(0.0095**2, 0.0195**2, n))
    th0 = rng.uniform(0, 2 * math.pi, n)
    omega = -48 * 2 * math.pi / 60  # clockwise swirl seen from +z (the screw)
    vz = rng.uniform(vz_min, vz_max, n)
    z0 = rng.uniform(zp - L + W, zp + W, n)
    rad = rng.uniform(0.81e-3, 0.99e-3, n)
    mass = 1560.0 * 4.0 / 3.0 * math.pi * rad**3

    def snap(t):
        th = th0 + omega * t
        pos = np.c_[R * np.cos(th), R * np.sin(th), z0 + vz * t]
        vel = np.c_[-omega * R * np.sin(th), omega * R * np.cos(th), vz]
        return pos, vel

    snaps, zs = [], []
    for k in range(n_int + 1):
        pos, vel = snap(k * dt)
        zs.append(pos[:, 2])
        snaps.append((k * dt, {"position": pos, "velocity": vel, "mass": mass, "radius": rad}))
    f = coarse_grain(grid, snaps, width=W)
    flux_t = f.momentum_density[..., 2].sum(axis=(1, 2)) * grid.dx * grid.dy  # kg/s per snapshot
    cg = (0.5 * flux_t[0] + flux_t[1:-1].sum() + 0.5 * flux_t[-1]) / n_int
    zs = np.array(zs)
    up = (zs[:-1] < zp) & (zs[1:] >= zp)
    down = (zs[:-1] >= zp) & (zs[1:] < zp)
    crossings = float(((up.astype(float) - down) * mass).sum() / T)
    return _case("plane_flux_vs_crossings", "mass_flow_rate", "kg/s", crossings, cg, 0.02,
                 {"plane_z_m": zp, "width_m": W, "dt_s": dt, "duration_s": T, "n_particles": n,
                  "vz_range_m_s": [vz_min, vz_max], "swirl_rad_s": omega, "annulus_m": [0.0095, 0.0195],
                  "expected_from": "mass of particles crossing the plane between snapshots / duration",
                  "crossings": int(up.sum() - down.sum())})


# -- Keys -------------------------------------------------------------------------------------------
def case_keys_quadratic(quick=False):
    rng = np.random.default_rng(3)
    x = np.linspace(-0.025, 0.025, 9)
    y = np.linspace(-0.02, 0.03, 6)
    c = rng.normal(size=6)
    f = lambda X, Y: c[0] + c[1] * X / 0.01 + c[2] * Y / 0.01 + c[3] * (X / 0.01) ** 2 + c[4] * X * Y / 1e-4 \
        + c[5] * (Y / 0.01) ** 2
    X, Y = np.meshgrid(x, y)
    pts = np.c_[rng.uniform(x[0], x[-1], 2000), rng.uniform(y[0], y[-1], 2000)]
    edge = np.array([[x[0], y[0]], [x[-1], y[-1]], [x[0], y[-1]], [x[-1], y[0]],
                     [0.5 * (x[0] + x[1]), y[0]], [x[-1], 0.5 * (y[-2] + y[-1])]])
    pts = np.r_[pts, edge, np.c_[np.full(50, x[0]), np.linspace(y[0], y[-1], 50)],
                np.c_[np.linspace(x[0], x[-1], 50), np.full(50, y[-1])]]
    exact = f(pts[:, 0], pts[:, 1])
    err = np.abs(interp2d(x, y, f(X, Y), pts) - exact).max() / np.abs(exact).max()
    return _case("keys_quadratic_exact", "max_relative_error", "1", 0.0, err, 1e-12,
                 {"nx": x.size, "ny": y.size, "coefficients": c.tolist(), "n_points": len(pts),
                  "includes_edges_and_corners": True})


def case_keys_convergence(quick=False):
    g = lambda X, Y: np.sin(2.0 * X) * np.cos(3.0 * Y) + np.exp(X * Y)
    ns = (16, 32, 64) if quick else (16, 32, 64, 128)
    q = np.linspace(0.0, 1.0, 401)
    Q = np.c_[np.repeat(q, 21), np.tile(np.linspace(0.0, 1.0, 21), q.size)]
    Q = np.r_[Q, Q[:, ::-1]]
    errs = []
    for n in ns:
        x = np.linspace(0.0, 1.0, n)
        X, Y = np.meshgrid(x, x)
        errs.append(float(np.abs(interp2d(x, x, g(X, Y), Q) - g(Q[:, 0], Q[:, 1])).max()))
    order = math.log2(errs[-2] / errs[-1])
    return _case("keys_convergence_order", "observed_order", "1", 3.0, order, 0.1,
                 {"field": "sin(2x)cos(3y)+exp(xy) on [0,1]^2", "nodes_per_edge": list(ns),
                  "max_errors": errs, "norm": "max over 16842 points incl. edges"})


# -- phase averaging ----------------------------------------------------------------------------------
def _synthetic_periodic(rng, n_periods, n_bins, shape, sigma):
    T = 1.25
    t = np.arange(n_periods * n_bins) * (T / n_bins)
    ph = 2 * math.pi * t / T
    yy, xx = np.meshgrid(np.linspace(-1, 1, shape[0]), np.linspace(-1, 1, shape[1]), indexing="ij")
    rho0 = 900.0 * (1.0 + 0.1 * np.cos(ph[:, None, None] + xx))
    v = np.stack([0.01 * np.sin(ph[:, None, None] + yy), 0.01 * np.cos(ph[:, None, None] - xx),
                  0.01 + 0.004 * np.sin(2 * ph[:, None, None] + xx * yy)], axis=-1)
    rho = rho0 * (1.0 + sigma * rng.normal(size=rho0.shape))
    p = rho0[..., None] * (v + 0.01 * sigma * rng.normal(size=v.shape))
    return T, t, rho, p, v[:n_bins]


def case_phase_average_synthetic(quick=False):
    rng = np.random.default_rng(5)
    n_bins, shape, sigma = 25, (12, 16), 0.05
    Ns = (1, 4, 16) if quick else (1, 2, 4, 8, 16, 32)
    errs = []
    for N in Ns:
        T, t, rho, p, v_true = _synthetic_periodic(rng, N, n_bins, shape, sigma)
        pa = phase_average(t, rho, p, period=T, threshold=1.0, n_periods=N)
        errs.append(float(np.sqrt(np.mean((pa.velocity - v_true) ** 2))))
    slope = float(np.polyfit(np.log(Ns), np.log(errs), 1)[0])
    return _case("phase_average_synthetic", "error_decay_exponent", "1", -0.5, slope, 0.1,
                 {"n_periods": list(Ns), "rms_errors_m_s": errs, "noise_relative": sigma, "n_bins": n_bins,
                  "grid": list(shape), "rule": "linear", "expected_from": "error of a mean of N samples ~ N^-1/2"})


def case_phase_average_offgrid(quick=False):
    """Snapshots not on the phase grid (Δt = 0.0093 s, T_S = 1.25 s, 125 bins, linear rule)."""
    T, n_bins, dt = 1.25, 125, 0.0093
    t = np.arange(0.0, 5 * T, dt)
    A = 0.01
    f = lambda tt: A * np.sin(2 * math.pi * tt / T)
    rho = np.full((t.size, 1, 1), 1000.0)
    p = rho[..., None] * np.stack([f(t), np.zeros_like(t), np.zeros_like(t)], axis=-1)[:, None, None, :]
    pa = phase_average(t, rho, p, period=T, threshold=1.0, n_bins=n_bins, n_periods=5, t_ref=0.0)
    err = float(np.abs(pa.velocity[:, 0, 0, 0] - f(pa.phase_times)).max())
    delta = T / n_bins
    bound = 0.5 * delta**2 * A * (2 * math.pi / T) ** 2  # |f''| δ²/2: tent-weighted mean within ±δ
    return _case("phase_average_offgrid_linear", "max_error_over_bound", "1", 0.0, err / bound, 1.0,
                 {"period_s": T, "n_bins": n_bins, "dt_s": dt, "amplitude_m_s": A, "bound_m_s": bound,
                  "max_error_m_s": err, "rule": "linear"})


# -- harmonic phase average (coarse_grain/harmonic.py) -----------------------------------------------------
def _ar1(rng, n, phi, size):
    e = np.empty((n,) + size)
    e[0] = rng.normal(size=size)
    w = rng.normal(size=(n,) + size) * math.sqrt(1 - phi ** 2)
    for i in range(1, n):
        e[i] = phi * e[i - 1] + w[i]
    return e


def case_harmonic_coverage(quick=False):
    """A first harmonic (a_1, b_1) = (0.3, −0.2) on a mean of 1 in AR(1) noise (φ = 0.8, σ = 0.4), 2 periods of
    125 snapshots: the share of draws whose 95 % interval of a_1 and of b_1 covers the truth."""
    rng = np.random.default_rng(24)
    T, n, draws = 1.25, 250, 200 if quick else 1000
    om = 2 * math.pi / T
    t = np.arange(n) * (T / 125)
    y = (1 + 0.3 * np.cos(om * t) - 0.2 * np.sin(om * t))[:, None] + 0.4 * _ar1(rng, n, 0.8, (draws,))
    f = harmonic_fit(t, y, omega=om, order=1)
    hw = f.interval(0.95)
    cover = 0.5 * (np.mean(np.abs(f.coef[1] - 0.3) <= hw[1]) + np.mean(np.abs(f.coef[2] + 0.2) <= hw[2]))
    return _case("harmonic_interval_coverage", "coverage_95", "1", 0.95, cover, 0.05,
                 {"draws": draws, "noise": "AR(1), phi 0.8, sigma 0.4", "snapshots": n, "periods": 2,
                  "blocks": f.n_blocks}, rel_error=abs(cover - 0.95))


def case_harmonic_false_positive(quick=False):
    """Noise only (AR(1), φ = 0.8): the share of series the test calls resolved at α = 0.05."""
    rng = np.random.default_rng(25)
    T, n, draws = 1.25, 250, 400 if quick else 2000
    om = 2 * math.pi / T
    t = np.arange(n) * (T / 125)
    f = harmonic_fit(t, 1 + 0.4 * _ar1(rng, n, 0.8, (draws,)), omega=om, order=1)
    rate = float(np.mean(f.p_value(1) < 0.05))
    return _case("harmonic_false_positive_rate", "false_positive_rate", "1", 0.05, rate, 0.04,
                 {"draws": draws, "alpha": 0.05, "noise": "AR(1), phi 0.8"}, rel_error=abs(rate - 0.05))


def case_harmonic_pattern(quick=False):
    """Particles drawn afresh at every snapshot with v_z = v_0 + A cos(ω t − π x / l) + noise: the median over the
    grid of the fitted first-harmonic amplitude of v_z (CG, then the fit of the stage) against A."""
    rng = np.random.default_rng(26)
    om, L, A, v0 = 48 * 2 * math.pi / 60, 0.03, 0.004, 0.01
    T = 2 * math.pi / om
    n_per, n = (3, 2000) if quick else (6, 4000)

    def snaps():
        for k in range(int(round(n_per * T / 0.01))):
            t = 0.01 * k
            pos = np.c_[rng.uniform(-0.6 * L, 0.6 * L, n), rng.uniform(-0.6 * L, 0.6 * L, n),
                        rng.uniform(-3e-3, 3e-3, n)]
            vel = np.zeros((n, 3))
            vel[:, 2] = v0 + A * np.cos(om * t - math.pi * pos[:, 0] / L) + 0.004 * rng.normal(size=n)
            rad = np.full(n, 1e-3)
            yield t, {"position": pos, "velocity": vel, "radius": rad, "mass": 1560 * 4 / 3 * math.pi * rad ** 3}

    st = CGSettings(plane_z=0.0, grid_length=L, n_x=9, n_y=7, width=4e-3, chamber_width=None, omega=om,
                    n_periods=n_per, harmonics=1, mask_density=10.0, noise_groups=0).validate()
    h = inlet_fields_from_snapshots(st, snaps(), t_ref=0.0)[0].harmonic
    amp = float(np.median(np.hypot(h.velocity[1, ..., 2], h.velocity[2, ..., 2])))
    return _case("harmonic_rotating_pattern", "first_harmonic_amplitude", "m/s", A, amp, 0.1,
                 {"periods": n_per, "particles_per_snapshot": n, "noise_m_s": 0.004, "mean_m_s": v0,
                  "resolved_share": float(h.velocity_resolved[..., 2].mean())})


CASES = {
    "lucy_integral_1d": lambda q: case_kernel_integral(1),
    "lucy_integral_2d": lambda q: case_kernel_integral(2),
    "lucy_integral_3d": lambda q: case_kernel_integral(3),
    "lucy_peak_3d": lambda q: case_lucy_peak(),
    "lucy_second_moment_3d": lambda q: case_lucy_second_moment(3),
    "gauss_integral_3d": lambda q: case_kernel_integral(3, "gauss"),
    "heaviside_integral_3d": lambda q: case_kernel_integral(3, "heaviside"),
    "lattice_density": case_lattice_density,
    "lattice_density_point_deviation": case_lattice_point_deviation,
    "uniform_velocity": case_uniform_velocity,
    "plane_flux_vs_crossings": case_plane_flux,
    "keys_quadratic_exact": case_keys_quadratic,
    "keys_convergence_order": case_keys_convergence,
    "phase_average_synthetic": case_phase_average_synthetic,
    "phase_average_offgrid_linear": case_phase_average_offgrid,
    "harmonic_interval_coverage": case_harmonic_coverage,
    "harmonic_false_positive_rate": case_harmonic_false_positive,
    "harmonic_rotating_pattern": case_harmonic_pattern,
}


def run_cases(quick: bool = False) -> list[dict]:
    """All CG verification cases (``quick``: smaller sizes for CI)."""
    return [fn(quick) for fn in CASES.values()]
