"""The friction smoothing speed v_0 reaches the value asked for, also below the strain-rate regularisation.

The first solve continues ε̇_0 from ε̇_ref down to its target with v_0 following it; v_0 then has to go on to
``friction_smoothing_rel`` ω_R R on its own, also below ε̇_0 / ε̇_ref.  The
smaller v_0 must also change the solution (the regularised Coulomb law μ p_n s/√(|s|² + v_0²) differs), else the
setting would be a no-op."""
import h5py  # noqa: F401  -- before dolfinx
import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

from fem.dpc import load_table  # noqa: E402
from fem.flow import FlowSettings, NipFlow  # noqa: E402
from fem.feeds import uniform_inlet  # noqa: E402
from meshes.nip_mesh import NipGeometry, NipMeshParams, build_nip_mesh  # noqa: E402

R, Z_GAP = 0.03, 0.074
GEO = NipGeometry(d_roll=2 * R, w_roll=0.03, gap=0.0045, w_chamber=0.05,
                  z_in=Z_GAP - R * math.sin(math.radians(45.0)), z_gap=Z_GAP)
OMEGA = 40.0 * 2 * math.pi / 60


def _first_solve(smoothing):
    mesh, ft = build_nip_mesh(GEO, NipMeshParams(n_z=8, n_y=3, n_x=2))
    s = FlowSettings(omega_roll=OMEGA, dt=0.3125 / 24, strain_rate_reg=3e-2 * OMEGA * R / GEO.gap,
                     friction_smoothing_rel=smoothing, seal_friction=0.0)
    fl = NipFlow(mesh, ft, GEO, s, load_table(), uniform_inlet(0.02))
    fl.initialise(0.0)
    return fl


def test_v0_reaches_its_target_below_rate0():
    v_roll = OMEGA * R
    fl_lo, fl_hi = _first_solve(0.005), _first_solve(0.1)
    assert math.isclose(float(fl_lo.v0.value), 0.005 * v_roll, rel_tol=1e-12)
    assert math.isclose(float(fl_hi.v0.value), 0.1 * v_roll, rel_tol=1e-12)
    # the two smoothings give different velocity fields (the setting is not a no-op)
    du = np.max(np.abs(fl_lo.u.x.array - fl_hi.u.x.array)) / np.max(np.abs(fl_hi.u.x.array))
    assert du > 1e-3, du
