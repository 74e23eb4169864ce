"""The FEM's inlet velocity u_in(x, y, t) [m/s]: uniform, a screw-like travelling wave, the CG field, each carried
from the feed plane to the FEM inlet plane (fem/flow/feed_transport.py); and the DEM's mass rate through the inlet,
∫ (ρ_CG/ρ_s) v_z dA, in the FEM's units (relative density × m³/s).
"""
from __future__ import annotations

import numpy as np

from coarse_grain.keys import InletInterpolator
from fem.flow.feed_transport import carried_inlet, section_grid
from fem.scene_settings import FEMSettings, feed_plane
from pipeline.contracts.inlet_fields import read_inlet_fields

__all__ = ["uniform_inlet", "periodic_inlet", "feed_inlet", "cg_inlet", "dem_inlet_rate"]


def uniform_inlet(speed: float):
    """Inlet callable u = (0, 0, speed)."""
    def f(points, t):
        p = np.asarray(points, float)
        out = np.zeros((len(p), 3))
        out[:, 2] = speed
        return out
    return f


def periodic_inlet(speed: float, amplitude: float, period: float, width: float):
    """Analytic screw-like inlet: u_z = speed (1 + amplitude sin(2π t/T_S − π x/w)), a lateral wave over the width
    travelling with the screw period (amplitude < 1)."""
    def f(points, t):
        p = np.asarray(points, float)
        out = np.zeros((len(p), 3))
        out[:, 2] = speed * (1.0 + amplitude * np.sin(2 * np.pi * t / period - np.pi * p[:, 0] / width))
        return out
    return f


def feed_inlet(st: FEMSettings, inlet):
    """The inlet callable the FEM uses: ``inlet`` (given on the feed plane) carried to the FEM inlet plane
    (fem/flow/feed_transport.py); returns (callable, transport record or None)."""
    if st.z_cg is None or st.geometry.z_in - st.z_cg < 1e-12:
        return inlet, None
    return carried_inlet(inlet, st.geometry, st.z_cg, st.period)


def cg_inlet(path, replicate: int | None = None):
    interp = InletInterpolator(read_inlet_fields(path), outside="clamp", replicate=replicate)

    def f(points, t):
        p = np.asarray(points, float)
        return interp.velocity(p[:, :2], t)
    return f, interp.period


def dem_inlet_rate(path, st: FEMSettings, particle_density: float, n: int = 41, n_t: int = 24) -> dict:
    """The DEM's mass rate through the FEM inlet, in the FEM's units (relative density × m³/s):
    ∫ (ρ_CG/ρ_s) v_z dA over the inlet rectangle (|x| ≤ w_R/2, |y| ≤ h_in), mean over one period (midpoint rule on
    an n × n grid, n_t phases).  The FEM carries ρ_in ∫ v_z dA with ρ_in = 0.30 (thesis 3.2.4), so the two differ by
    the CG solid fraction over ρ_in (docs/notes/2026-12-fem-flow-history.md, "Inlet density and mass flow")."""
    interp = InletInterpolator(read_inlet_fields(path), outside="clamp")
    pts, dA, times = section_grid(st.geometry, feed_plane(st), n, interp.period, n_t)
    pts = pts[:, :2]
    dem, vol = [], []
    for t in times:
        vz = interp.velocity(pts, t)[:, 2]
        phi = interp.mass_density(pts, t) / particle_density
        dem.append(float(np.sum(phi * vz) * dA))
        vol.append(float(np.sum(vz) * dA))
    q_dem, q_vol = float(np.mean(dem)), float(np.mean(vol))
    return {"dem_inlet_mass_rate": q_dem,
            "dem_inlet_solid_fraction_flux_weighted": q_dem / q_vol if q_vol else float("nan"),
            "fem_inlet_mass_rate_nominal": st.flow.inlet_density * q_vol,
            "fem_over_dem_inlet_mass_rate": st.flow.inlet_density * q_vol / q_dem if q_dem else float("nan")}
