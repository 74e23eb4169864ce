"""The flow stress the solver uses: its UFL form (fem.dpc.stress_ufl, evaluated by dolfinx) against its NumPy form
(fem.dpc.stress_from_rate) at the same strain rates and densities."""
import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")  # must precede dolfinx
dolfinx = pytest.importorskip("dolfinx")

from fem.dpc import dpc_parameters, stress_from_rate, stress_ufl  # noqa: E402


def _ufl_stress_at(D, rho, eps0, c_v):
    """Evaluate stress_ufl on a one-cell mesh with a constant rate tensor D and constant density rho."""
    from mpi4py import MPI
    mesh = dolfinx.mesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1)
    c = dpc_parameters(np.array([rho]))
    k = {n: dolfinx.fem.Constant(mesh, float(getattr(c, n)[0])) for n in ("Pa", "A", "A_t", "B")}
    Dc = dolfinx.fem.Constant(mesh, np.asarray(D, float))
    s = stress_ufl(Dc, k["Pa"], k["A"], k["A_t"], k["B"], dolfinx.fem.Constant(mesh, eps0),
                   dolfinx.fem.Constant(mesh, c_v))
    expr = dolfinx.fem.Expression(s, np.array([[0.25, 0.25, 0.25]]))
    return expr.eval(mesh, np.array([0], dtype=np.int32)).reshape(3, 3)


rng = np.random.default_rng(7)
_CASES = []
for rho in (0.3, 0.47, 0.72, 0.93):
    for kind in ("compaction", "dilation", "shear"):
        G = rng.normal(size=(3, 3))
        D = 0.5 * (G + G.T)
        D -= np.trace(D) / 3 * np.eye(3)
        D += {"compaction": -1.5, "dilation": 0.4, "shear": 0.0}[kind] * np.eye(3)
        _CASES.append((rho, kind, 10.0 * D))


@pytest.mark.parametrize("rho,kind,D", _CASES)
def test_ufl_stress_matches_the_numpy_form(rho, kind, D):
    eps0, c_v = 0.3, 2e-3
    got = _ufl_stress_at(D, rho, eps0, c_v)
    ref = stress_from_rate(D, rho, eps0=eps0, c_v=c_v)
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
