"""Export the B050H press of a scene to STL files (one per wall part, m, at t = 0), for ParaView, triangle-mesh runs
and other DEM codes (LIGGGHTS ``fix mesh/surface``).

``python -m dem.scenes.b050h_stl SCENE [OUTDIR] [--resolution M]`` writes ``OUTDIR/<part>.stl`` (default
``meshes/b050h/``; binary STL, 50 bytes per triangle) and ``OUTDIR/parts.json`` (part name -> role, operational
angular velocity in rad/s about its axis, axis point and direction), so a deck can attach each file's motion.
The geometry is :func:`dem.scenes.b050h.b050h_geometry`; the triangles come from ``dem.walls.triangulate`` (and the
casing window's own triangulation), with every vertex on the exact surface and edges no longer than ``resolution``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import meshio
import numpy as np

from pipeline.atomic import atomic_path
from pipeline.scene import load_scene

from .b050h import b050h_geometry
from .walls import part_triangles

__all__ = ["export_stl"]

DEFAULT_DIR = Path(__file__).resolve().parents[2] / "meshes" / "b050h"   # the STL files kept in the repository


def export_stl(scene, outdir=DEFAULT_DIR, resolution: float | None = None) -> dict:
    """Write one STL per part of the scene's press into ``outdir``; returns {part: path}."""
    g = b050h_geometry(scene)
    res = float(resolution or 2 * g.r_max)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths, meta = {}, {}
    for p in g.parts:
        V, F = part_triangles(p, res)
        path = outdir / f"{p.name}.stl"
        with atomic_path(path) as tmp:
            meshio.write(tmp, meshio.Mesh(np.asarray(V, float), [("triangle", np.asarray(F, np.int64))]),
                         file_format="stl", binary=True)
        paths[p.name] = path
        meta[p.name] = {"file": path.name, "role": p.role, "omega_rad_s": p.omega,
                        "axis_point": None if p.rot_point is None else np.asarray(p.rot_point).tolist(),
                        "axis_dir": None if p.rot_axis is None else np.asarray(p.rot_axis).tolist(),
                        "triangles": int(len(F))}
    (outdir / "parts.json").write_text(json.dumps({"scene": scene.name, "resolution_m": res, "units": "m",
                                                   "parts": meta}, indent=2) + "\n")
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m dem.scenes.b050h_stl", description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("outdir", nargs="?", default=str(DEFAULT_DIR))
    ap.add_argument("--resolution", type=float, default=None, help="largest triangle edge in m (default 2 r_max)")
    a = ap.parse_args(argv)
    paths = export_stl(load_scene(a.scene), a.outdir, a.resolution)
    for p in paths.values():
        print(f"{p} ({p.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
