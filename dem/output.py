"""Output: snapshots into ``particles.h5`` (pipeline.contracts.particles) and VTU files for ParaView.

VTU (VTK XML UnstructuredGrid, ASCII for portability, one vertex cell per particle) with point data
``radius`` (m), ``id``, ``velocity`` (m/s), ``omega`` (rad/s), ``material``; written atomically.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.atomic import write_text
from pipeline.contracts.particles import ParticlesWriter

__all__ = ["write_vtu", "ParticlesOutput", "SnapshotCallback"]


def _arr(name, a, ncomp, vtype):
    a = np.asarray(a)
    fmt = "%d" if vtype.startswith("Int") else "%.9g"
    body = " ".join(fmt % v for v in a.reshape(-1))
    return (f'        <DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="ascii">\n'
            f"          {body}\n        </DataArray>\n")


def write_vtu(path, position, radius, ids=None, velocity=None, omega=None, material=None, time=None):
    """Write particles as a VTU file (atomic)."""
    path = Path(path)
    n = len(position)
    pd = _arr("radius", radius, 1, "Float64")
    if ids is not None:
        pd += _arr("id", ids, 1, "Int64")
    if velocity is not None:
        pd += _arr("velocity", velocity, 3, "Float64")
    if omega is not None:
        pd += _arr("omega", omega, 3, "Float64")
    if material is not None:
        pd += _arr("material", material, 1, "Int32")
    fd = ""
    if time is not None:
        fd = ('    <FieldData>\n      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" '
              f'format="ascii">{float(time):.12g}</DataArray>\n    </FieldData>\n')
    text = ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n  <UnstructuredGrid>\n' + fd +
            f'    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">\n'
            '      <PointData Scalars="radius">\n' + pd + "      </PointData>\n"
            "      <Points>\n" + _arr("Points", position, 3, "Float64") + "      </Points>\n"
            "      <Cells>\n" + _arr("connectivity", np.arange(n), 1, "Int64")
            + _arr("offsets", np.arange(1, n + 1), 1, "Int64") + _arr("types", np.ones(n, np.int64), 1, "UInt8")
            + "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n")
    write_text(path, text)


class ParticlesOutput:
    """Context manager around ``pipeline.contracts.particles.ParticlesWriter``."""

    def __init__(self, path, scene_text="", attrs=None):
        self.writer = ParticlesWriter(path, scene_text=scene_text, attrs=attrs)

    def snapshot(self, sim, group="full", mask=None):
        sel = slice(None) if mask is None else np.asarray(mask, bool)
        self.writer.add_snapshot(sim.t, ids=sim.ids[sel], position=sim.position[sel],
                                 velocity=sim.velocity[sel], omega=sim.omega[sel], radius=sim.radius[sel],
                                 mass=sim.mass[sel], group=group)

    def close(self):
        self.writer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SnapshotCallback:
    """Callback writing a ``full`` snapshot (and optionally a VTU file) every call.

    Use as ``Callback(every, SnapshotCallback(out, vtu_dir=...))``."""

    def __init__(self, output: ParticlesOutput | None = None, vtu_dir=None, group="full"):
        self.output = output
        self.vtu_dir = Path(vtu_dir) if vtu_dir else None
        self.group = group
        self.count = 0
        if self.vtu_dir:
            self.vtu_dir.mkdir(parents=True, exist_ok=True)

    def __call__(self, sim):
        if self.output is not None:
            self.output.snapshot(sim, self.group)
        if self.vtu_dir is not None:
            write_vtu(self.vtu_dir / f"particles_{self.count:06d}.vtu", sim.position, sim.radius, sim.ids,
                      sim.velocity, sim.omega, sim.material, sim.t)
        self.count += 1
