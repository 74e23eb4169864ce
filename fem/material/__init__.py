"""Die compaction references of the DPC material (:mod:`fem.dpc`): the density-pressure curve a powder column follows.

- :mod:`fem.material.die` -- confined uniaxial (die) compaction, rigid-plastic, associated flow on the cap (eq. 3.4).
- :mod:`fem.material.die_elastoplastic` -- Abaqus-style elasto-plastic integration of the same path.
"""

from fem.material.die import DieCurve, compare_die_curve, density_at_axial_stress, die_compaction_curve
from fem.material.die_elastoplastic import DieCurveEP, die_compaction_elastoplastic

__all__ = ["DieCurve", "DieCurveEP", "compare_die_curve", "density_at_axial_stress", "die_compaction_curve",
           "die_compaction_elastoplastic"]
