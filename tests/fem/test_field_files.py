"""The FEM's field files (fem/flow/field_files.py): velocity in VTX, relative density and pressure (−tr σ/3,
projected onto P1) in one XDMF file, one entry per write. On a 2×2×2 unit cube with a uniform stress."""
import h5py
import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")


class _Flow:
    """The attributes FieldFiles reads from NipFlow: comm, mesh, Q, dx, u, rho, sigma."""

    def __init__(self, p0):
        import dolfinx_solver  # noqa: F401
        import basix.ufl
        import dolfinx
        import ufl
        from mpi4py import MPI
        self.comm = MPI.COMM_WORLD
        self.mesh = dolfinx.mesh.create_unit_cube(self.comm, 2, 2, 2)
        cell = self.mesh.basix_cell()
        V = dolfinx.fem.functionspace(self.mesh, basix.ufl.element("Lagrange", cell, 2, shape=(3,)))
        self.Q = dolfinx.fem.functionspace(self.mesh, ("Lagrange", 1))
        self.dx = ufl.dx(domain=self.mesh)
        self.u = dolfinx.fem.Function(V, name="velocity")
        self.u.interpolate(lambda x: np.vstack([0 * x[0], 0 * x[0], 0.1 + x[2]]))
        self.rho = dolfinx.fem.Function(self.Q, name="relative_density")
        self.rho.x.array[:] = 0.3
        self.sigma = lambda w: -p0 * ufl.Identity(3) + 0 * ufl.sym(ufl.grad(w))


def test_fields_written_per_time_step(tmp_path):
    from fem.flow.field_files import FieldFiles
    flow = _Flow(p0=2.5e6)
    ff = FieldFiles(flow, tmp_path)
    ff.write(0.1)
    flow.rho.x.array[:] = 0.5
    ff.write(0.2)
    ff.write(0.2)                      # the last step again (the run's end): skipped, not a second entry
    ff.close()
    assert (tmp_path / "velocity.bp").is_dir()
    xdmf = (tmp_path / "fields.xdmf").read_text()
    assert xdmf.count('<Attribute Name="relative_density"') == 2 and xdmf.count('<Attribute Name="pressure"') == 2
    assert xdmf.count('<Time Value="0.2') == 2
    with h5py.File(tmp_path / "fields.h5", "r") as f:
        p = [np.asarray(f["Function/pressure"][k]) for k in sorted(f["Function/pressure"])]
        rho = [np.asarray(f["Function/relative_density"][k]) for k in sorted(f["Function/relative_density"])]
    assert len(p) == 2 and np.allclose(p[0], 2.5e6, rtol=1e-10)
    assert np.allclose(rho[0], 0.3) and np.allclose(rho[1], 0.5)
