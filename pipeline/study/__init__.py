"""``rollcomp study accuracy-cost SCENE``: what accuracy costs in time (architecture principle 2).

For each stage a *ladder* varies one fidelity knob over *rungs* (scene overrides); every rung is run, its wall time
recorded, and the outputs that matter are compared with the finest rung (the reference):

- DEM: time step, Young's modulus (softening with the time step scaled), particle radius, analytic vs triangulated
  walls — outputs: steady throughput, inlet v_z field, oscillation amplitude of the mean v_x at z1;
- CG (on one DEM run): Δ/r_P, grid spacing, number of periods N — output: the inlet v_z field;
- FEM (on one CG field): mesh size, time steps per period, regularising strain rate, transition α, simulated
  periods (the transient) — outputs: peak roll pressure, ribbon density mean and A/B amplitude, ribbon map.

Errors are relative: |q − q_ref| / |q_ref| for scalars; for fields the L2 norm of the difference over the grid
divided by the L2 norm of the reference field (both where the reference is valid).

The noise floor of the DEM outputs (period split and seed) is ``noise.py``'s; DEM rows whose error is below the
larger available floor of their output get the status ``below noise``. Results go to
``results/<scene>/study/accuracy_cost.csv`` with one log-log plot per stage;
``docs/notes/2026-12-accuracy-cost-tables.md`` is written from the CSV by :func:`write_markdown`.

Modules: ``ladders`` (rungs per knob), ``errors`` (a rung's outputs against the reference), ``noise`` (the floors),
``timing`` (CPU, wall, load), ``run`` (the rung folders, :func:`run_study`), ``table`` (the CSV), ``plots``,
``markdown`` (the tables and the docs splice).
"""
from __future__ import annotations

from .errors import field_error, phase_difference, phase_lag, ribbon_map_error
from .ladders import (DEM_THROUGH_FEM_KNOB, PRESET_KNOB, SEED_KNOB, STAGES, Ladder, Rung, apply_overrides,
                      guard_limit, ladders)
from .markdown import doc_tag, splice_docs, write_markdown
from .noise import mark_noise, noise_floor, period_split_floor
from .run import run_study, scene_diff
from .table import FIELDS, merge_ladders
from .timing import run_base_stage

__all__ = ["Rung", "Ladder", "ladders", "run_study", "run_base_stage", "write_markdown", "apply_overrides",
           "field_error", "noise_floor", "period_split_floor", "mark_noise", "guard_limit", "ribbon_map_error",
           "phase_lag", "phase_difference", "scene_diff", "splice_docs", "doc_tag", "merge_ladders", "FIELDS",
           "STAGES", "SEED_KNOB", "PRESET_KNOB", "DEM_THROUGH_FEM_KNOB"]
