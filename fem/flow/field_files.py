"""The FEM's field files for ParaView, one time step per write:

* ``velocity.bp`` — the velocity u (m/s) in its own space (Lagrange of degree ``fem.velocity_degree``), VTX:
  XDMF holds only fields of the mesh's degree, VTX holds any;
* ``fields.xdmf`` (+ ``fields.h5``) — the P1 fields: ``relative_density`` ρ (-) and ``pressure`` (Pa), the mean
  compressive stress p = −tr σ(u)/3 of the DPC material, a lumped L2 projection onto P1 (the same projection as
  the roll contact pressure of :mod:`fem.flow.outputs`).

Collective: every rank calls :meth:`FieldFiles.write` and :meth:`FieldFiles.close`.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["FieldFiles"]


class FieldFiles:
    def __init__(self, flow, outdir):
        import dolfinx
        import dolfinx.fem.petsc  # noqa: F401
        import ufl
        from dolfinx.io import VTXWriter, XDMFFile

        outdir = Path(outdir)
        if flow.comm.rank == 0:
            outdir.mkdir(parents=True, exist_ok=True)
        flow.comm.barrier()
        self.flow = flow
        Q = flow.Q
        w = ufl.TestFunction(Q)
        self._lump = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(w * flow.dx))
        self._lump.ghostUpdate(addv=_add(), mode=_rev())
        self.pressure = dolfinx.fem.Function(Q, name="pressure")
        self._p_form = dolfinx.fem.form(-ufl.tr(flow.sigma(flow.u)) / 3 * w * flow.dx)
        self.vtx = VTXWriter(flow.comm, str(outdir / "velocity.bp"), [flow.u], engine="BP4")
        self.xdmf = XDMFFile(flow.comm, str(outdir / "fields.xdmf"), "w")
        self.xdmf.write_mesh(flow.mesh)
        self._last_t = None

    def _project_pressure(self):
        import dolfinx.fem.petsc
        b = dolfinx.fem.petsc.assemble_vector(self._p_form)
        b.ghostUpdate(addv=_add(), mode=_rev())
        self.pressure.x.petsc_vec.pointwiseDivide(b, self._lump)
        self.pressure.x.scatter_forward()
        b.destroy()

    def write(self, t: float) -> None:
        """The fields at time ``t``; a time not after the last one written is skipped (the run's last step is
        written by the step callback and again at the end; XDMF cannot hold one time twice)."""
        if self._last_t is not None and t <= self._last_t:
            return
        self._last_t = t
        self.vtx.write(t)
        self._project_pressure()
        self.xdmf.write_function(self.flow.rho, t)
        self.xdmf.write_function(self.pressure, t)

    def close(self) -> None:
        self.vtx.close()
        self.xdmf.close()
        self._lump.destroy()


def _add():
    from petsc4py import PETSc
    return PETSc.InsertMode.ADD


def _rev():
    from petsc4py import PETSc
    return PETSc.ScatterMode.REVERSE
