"""FEM stage: the DEM mass rate through the FEM inlet against the FEM's nominal ρ_in ∫ v_z dA (docs/fem-flow.md,
"Inlet density and mass flow").  Synthetic CG field with a uniform solid fraction φ and a linear v_z(x): the ratio
is ρ_in/φ exactly and the rates are the analytic integrals."""
import h5py  # noqa: F401  -- before dolfinx
import numpy as np
import pytest

from pipeline.contracts.inlet_fields import InletFields, write_inlet_fields


def test_dem_inlet_rate_against_analytic(tmp_path):
    from fem.feeds import dem_inlet_rate
    from fem.scene_settings import FEMSettings
    from meshes.nip_mesh import NipGeometry
    geo = NipGeometry(z_in=0.19)
    st = FEMSettings(geometry=geo)
    x = np.linspace(-0.03, 0.03, 13)
    y = np.linspace(-0.02, 0.02, 9)
    nt, rho_s, phi = 4, 1560.0, 0.6
    X = np.broadcast_to(x, (nt, len(y), len(x)))
    vz = 0.01 * (1.0 + 10.0 * X)                            # m/s, linear in x: the midpoint rule is exact
    vel = np.zeros((nt, len(y), len(x), 3))
    vel[..., 2] = vz
    md = np.full((nt, len(y), len(x)), phi * rho_s)
    f = InletFields(x=x, y=y, z_plane=0.19, period=1.0, phase_times=np.arange(nt) / nt, mass_density=md,
                    momentum_density=md[..., None] * vel, velocity=vel, mask=np.ones(md.shape, bool),
                    volume_fraction=np.full(md.shape, phi), count=np.full(md.shape, 10.0))
    path = tmp_path / "inlet_fields.h5"
    write_inlet_fields(path, f)
    r = dem_inlet_rate(path, st, rho_s)
    area = float(geo.area(geo.z_in))
    assert r["dem_inlet_mass_rate"] == pytest.approx(phi * 0.01 * area, rel=1e-9)      # ∫ x dA = 0
    assert r["fem_inlet_mass_rate_nominal"] == pytest.approx(0.30 * 0.01 * area, rel=1e-9)
    assert r["fem_over_dem_inlet_mass_rate"] == pytest.approx(0.30 / phi, rel=1e-9)
    assert r["dem_inlet_solid_fraction_flux_weighted"] == pytest.approx(phi, rel=1e-9)
