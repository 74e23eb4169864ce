"""Nip mesh: tagged boundary areas and volume against the analytic geometry (roll arcs, chamber, seals)."""
import numpy as np
import pytest
from scipy.integrate import quad

from meshes.nip_mesh import TAGS, NipGeometry, NipMeshError, NipMeshParams, build_nip_mesh, roll_surface_y

pytest.importorskip("dolfinx_solver")  # must precede dolfinx
dolfinx = pytest.importorskip("dolfinx")


def _areas(mesh, ft):
    import ufl
    from dolfinx.fem import assemble_scalar, form
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=ft)
    a = {k: mesh.comm.allreduce(assemble_scalar(form(1.0 * ds(v)))) for k, v in TAGS.items()}
    a["volume"] = mesh.comm.allreduce(assemble_scalar(form(1.0 * ufl.dx(domain=mesh))))
    return a


def _exact(g: NipGeometry):
    R, w = g.radius, g.w_roll
    H = 0.5 * g.w_chamber
    zm = g.z_meet
    phi = np.arcsin((g.z_gap - zm) / R)          # roll arc angle from the gap to z_meet
    side = 2 * quad(lambda z: float(g.half_height(z)), g.z_in, g.z_gap, points=[zm])[0]
    return {"inlet": 2 * H * w, "outlet": g.gap * w, "upper_roll": R * phi * w, "lower_roll": R * phi * w,
            "left_seal": side, "right_seal": side, "chamber_walls": 2 * (zm - g.z_in) * w, "volume": side * w}


@pytest.mark.parametrize("cell", ["hexahedron", "tetrahedron"])
def test_areas_and_volume_converge_to_geometry(cell):
    g = NipGeometry()
    assert abs(g.z_meet - 0.16462) < 1e-4            # rolls meet the 6 cm chamber near the scene's z2 = 16.5 cm
    ex = _exact(g)
    errs = []
    for r in (1, 2):
        a = _areas(*build_nip_mesh(g, NipMeshParams(n_z=12, n_y=3, n_x=2, refine=r, cell=cell)))
        for k in ("inlet", "outlet", "chamber_walls"):    # flat faces: exact
            assert a[k] == pytest.approx(ex[k], rel=1e-10)
        errs.append(max(abs(a[k] - ex[k]) / ex[k] for k in ("upper_roll", "lower_roll", "left_seal", "volume")))
    assert errs[1] < 1e-2 and errs[1] < 0.5 * errs[0]      # faceted arcs converge (2nd order)


def test_roll_surface_and_bad_parameters():
    g = NipGeometry()
    assert roll_surface_y(g, g.z_gap) == pytest.approx(g.gap / 2)
    assert float(g.half_height(g.z_in)) == pytest.approx(g.w_chamber / 2)
    with pytest.raises(NipMeshError, match="gap"):
        NipGeometry(gap=-1.0)
    with pytest.raises(NipMeshError, match="n_y"):
        NipMeshParams(n_y=0)
    with pytest.raises(NipMeshError, match="w_chamber"):
        NipGeometry(w_chamber=0.2)
