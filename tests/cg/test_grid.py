import pytest

from coarse_grain.grid import GridError, PlaneGrid, check_width, thesis_grid


def test_thesis_grid_spacing():
    g = thesis_grid()
    assert (g.n_x, g.n_y) == (39, 25)
    assert g.dx == pytest.approx(0.05 / 40) and g.dy == pytest.approx(0.05 / 26)
    assert g.x[0] == pytest.approx(-0.025 + 0.00125) and g.x[-1] == pytest.approx(0.025 - 0.00125)
    assert g.z_plane == 0.15 and g.is_z_plane
    assert g.node_positions().shape == (25, 39, 3)


def test_eq_3_10_holds_for_thesis_values_and_names_both_sides():
    g = thesis_grid()
    check_width(g, 2.25e-3, chamber_width=0.06, max_radius=0.99e-3)  # thesis: both sides satisfied
    with pytest.raises(GridError, match=r"max\(dx, dy\) = 0.00192308 m must be < Δ = 0.0015 m"):
        check_width(g, 1.5e-3)
    with pytest.raises(GridError, match=r"w/2 − l/2 − max\(r_j\)"):
        check_width(g, 2.25e-3, chamber_width=0.054, max_radius=0.99e-3)


def test_bad_grid_parameters():
    with pytest.raises(GridError, match="n_x"):
        PlaneGrid(n_x=0)
    with pytest.raises(GridError, match="length_y"):
        PlaneGrid(length_y=-1.0)
    with pytest.raises(GridError, match="orthogonal"):
        PlaneGrid(e1=(1, 0, 0), e2=(1, 1, 0))
