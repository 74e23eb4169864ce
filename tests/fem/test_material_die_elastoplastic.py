"""Elasto-plastic (Abaqus-style) die integration: rigid-plastic limit, step convergence, loaded vs plastic density."""

import numpy as np
import pytest

from fem.dpc import MaterialInputError
from fem.material.die import die_compaction_curve
from fem.material.die_elastoplastic import die_compaction_elastoplastic


def test_stiff_elasticity_converges_to_the_rigid_plastic_die_curve_as_one_over_E():
    errs = []
    for scale in (1e3, 1e5):
        c = die_compaction_elastoplastic(0.9, 100, elastic_scale=scale, n_out=20, start_rho=0.35)
        ref = die_compaction_curve(c.rho).axial_stress
        errs.append(float(np.max(np.abs(c.axial_stress / ref - 1.0))))
        assert np.max(np.abs(c.rho_plastic / c.rho - 1.0)) < 10.0 / scale  # elastic strain ~ stress / E
    assert errs[1] < 3e-5
    assert 30.0 < errs[0] / errs[1] < 300.0  # O(1/E): a 100x stiffer material is ~100x closer


def test_real_elasticity_step_convergence_and_loaded_density_above_plastic():
    coarse = die_compaction_elastoplastic(0.6, 400, n_out=10)
    fine = die_compaction_elastoplastic(0.6, 1600, n_out=10)
    np.testing.assert_allclose(coarse.rho, fine.rho, rtol=1e-12)
    assert np.max(np.abs(coarse.axial_stress[1:] / fine.axial_stress[1:] - 1.0)) < 2e-3
    assert fine.region[0] == -1 and np.all(fine.region[2:] >= 0)
    assert np.all(fine.rho[1:] > fine.rho_plastic[1:])
    assert np.all(np.diff(fine.axial_stress) > 0)


def test_bad_input():
    with pytest.raises(MaterialInputError, match="rho_max"):
        die_compaction_elastoplastic(1.2)
    with pytest.raises(MaterialInputError, match="start_rho"):
        die_compaction_elastoplastic(0.6, start_rho=0.7)
