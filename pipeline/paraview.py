"""ParaView files of the DEM particles, made from ``particles.h5`` after the DEM stage (so every engine gets them):
``dem/paraview/particles.pvd``, a time series with one VTU file per full snapshot (``dem.full_snapshot_interval``).

Each VTU holds one vertex per particle, base64 binary inline, with point data ``radius`` (m), ``id``, ``velocity``
(m/s), ``omega`` (rad/s) and ``mass`` (kg); open the .pvd and use the Point Gaussian representation scaled by
``radius`` to see spheres. The CG-plane snapshots are not converted (they are slices of the same particles).
"""
from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from .atomic import write_text
from .contracts.particles import read_particles

__all__ = ["write_vtu", "particles_to_paraview"]

_VTK_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.int64): "Int64", np.dtype(np.uint8): "UInt8"}


def _data_array(name: str, a: np.ndarray) -> str:
    a = np.ascontiguousarray(a)
    if a.dtype not in _VTK_TYPES:
        a = a.astype(np.int64 if np.issubdtype(a.dtype, np.integer) else np.float64)
    ncomp = 1 if a.ndim == 1 else a.shape[1]
    raw = a.tobytes()
    body = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    return (f'<DataArray type="{_VTK_TYPES[a.dtype]}" Name="{name}" NumberOfComponents="{ncomp}" '
            f'format="binary">{body}</DataArray>\n')


def write_vtu(path, position, point_data: dict, time: float | None = None) -> Path:
    """Particles as a VTU file (vertex cells, base64 binary), written atomically."""
    path = Path(path)
    n = len(position)
    fd = ("<FieldData>" + _data_array("TimeValue", np.array([float(time)])) + "</FieldData>\n"
          if time is not None else "")
    pd = "".join(_data_array(k, np.asarray(v)) for k, v in point_data.items())
    text = ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<UnstructuredGrid>\n' + fd +
            f'<Piece NumberOfPoints="{n}" NumberOfCells="{n}">\n<PointData Scalars="radius">\n{pd}</PointData>\n'
            "<Points>\n" + _data_array("Points", np.asarray(position, np.float64).reshape(n, 3)) + "</Points>\n"
            "<Cells>\n" + _data_array("connectivity", np.arange(n, dtype=np.int64))
            + _data_array("offsets", np.arange(1, n + 1, dtype=np.int64))
            + _data_array("types", np.ones(n, np.uint8)) + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
    write_text(path, text)
    return path


def particles_to_paraview(particles_h5, outdir, group: str = "full") -> Path | None:
    """One VTU per snapshot of ``group`` of ``particles_h5`` and ``particles.pvd`` in ``outdir``; None if the file
    has no such group."""
    outdir = Path(outdir)
    with read_particles(particles_h5) as pf:
        g = pf.groups.get(group)
        if g is None or len(g) == 0:
            return None
        outdir.mkdir(parents=True, exist_ok=True)
        for old in outdir.glob("particles_*.vtu"):    # a rerun's snapshots replace the last run's
            old.unlink()
        entries = []
        for i, (t, s) in enumerate(g):
            name = f"particles_{i:05d}.vtu"
            write_vtu(outdir / name, s["position"], {"radius": s["radius"], "id": s["ids"],
                                                     "velocity": s["velocity"], "omega": s["omega"],
                                                     "mass": s["mass"]}, time=t)
            entries.append(f'<DataSet timestep="{t:.12g}" part="0" file="{name}"/>')
    pvd = outdir / "particles.pvd"
    write_text(pvd, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0">\n<Collection>\n'
                  + "\n".join(entries) + "\n</Collection>\n</VTKFile>\n")
    return pvd
