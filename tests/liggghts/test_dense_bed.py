"""The shared dense-bed definition: geometry invariants, and a tiny LIGGGHTS run of its deck."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from dem.liggghts.dense_bed import TABLE_3_2, dense_bed, dense_bed_deck, run_dense_bed

from liggghts_helpers import needs_liggghts


@pytest.mark.parametrize("n", [500, 20000])
def test_bed_has_no_overlap_fits_the_box_and_is_seeded(n):
    b = dense_bed(n, seed=7)
    assert b.position.shape == (n, 3) and b.radius.shape == (n,)
    assert b.radius.min() >= 0.81e-3 and b.radius.max() <= 0.99e-3
    pairs = cKDTree(b.position).query_pairs(2 * b.radius.max(), output_type="ndarray")
    i, j = pairs.T
    gap = np.linalg.norm(b.position[i] - b.position[j], axis=1) - b.radius[i] - b.radius[j]
    assert gap.min() > 0
    lo, hi = np.array(b.box_lo), np.array(b.box_hi)
    assert np.all(b.position - b.radius[:, None] > lo) and np.all(b.position + b.radius[:, None] < hi)
    width = hi[0] - lo[0]
    height = b.position[:, 2].max() - lo[2]
    assert 0.7 < height / width < 1.5
    b2 = dense_bed(n, seed=7)
    np.testing.assert_array_equal(b.position, b2.position)
    assert not np.array_equal(dense_bed(n, seed=8).radius, b.radius)
    assert b.materials == TABLE_3_2 and b.dt == 1e-6


def test_bed_deck_text(tmp_path):
    p = dense_bed_deck(500, 7, tmp_path, n_settle=10, n_time=5)
    t = p.read_text()
    assert "hard_particles yes" in t and "rolling_friction cdt" in t
    assert t.count("wall/gran") == 6 and t.count("\nrun ") == 1 and "write_dump all custom settled.dump" in t
    assert "coefficientRestitution peratomtypepair 2 0.83 0.8 0.8 0.8" in t
    with pytest.raises(ValueError, match="n ="):
        dense_bed(3)


@needs_liggghts
@pytest.mark.liggghts
def test_tiny_bed_runs_in_liggghts(tmp_path):
    r = run_dense_bed(300, 7, tmp_path, n_settle=3000, n_time=500)
    assert r["time_steps"] == 500 and r["settle_steps"] == 3000
    assert 0 < r["us_per_particle_step"] < 1e3 and r["cpu_us_per_particle_step"] > 0
    settled = tmp_path / "settle" / "settled.dump"
    stamp = settled.stat().st_mtime_ns
    run_dense_bed(300, 7, tmp_path, n_settle=3000, n_time=100)  # same bed: settling reused
    assert settled.stat().st_mtime_ns == stamp
