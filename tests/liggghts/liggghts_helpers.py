import shutil

import pytest

HAVE_LIGGGHTS = shutil.which("liggghts") is not None
needs_liggghts = pytest.mark.skipif(
    not HAVE_LIGGGHTS, reason="liggghts not on PATH (install with: apt-get install liggghts)"
)


def write_square_stl(path, half, z=0.0, n=4):
    """ASCII STL of the square [-half, half]^2 at height z, n x n cells of two triangles, normals +z."""
    import numpy as np

    g = np.linspace(-half, half, n + 1)
    out = ["solid square"]
    for i in range(n):
        for j in range(n):
            a, b, c, d = (g[i], g[j]), (g[i + 1], g[j]), (g[i + 1], g[j + 1]), (g[i], g[j + 1])
            for tri in ((a, b, c), (a, c, d)):
                out.append("facet normal 0 0 1\nouter loop")
                out += [f"vertex {float(p[0])!r} {float(p[1])!r} {float(z)!r}" for p in tri]
                out.append("endloop\nendfacet")
    out.append("endsolid square")
    path.write_text("\n".join(out) + "\n")
    return path
