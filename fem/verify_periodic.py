"""Verification of the FEM's periodic state on the default scene's domain (docs/fem-flow.md, "Inlet plane").

The quick scene's nip (scenes/b050h_quick.yaml: inlet on the rolls at 35°, 4 mm mesh; the full variant: the
standard scene's 2.9 mm mesh) fed uniformly for a ribbon density of 0.6, from a cold start (ρ = ρ_in everywhere).
The march stops at the periodic criterion (fem/flow/march.py ``settled_run``); a second, long march (12 T_S quick,
24 T_S full) is the reference the stopped state must equal.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx (see fem/stage.py)
import numpy as np

from fem.feeds import uniform_inlet
from fem.nip_run import run_settings
from fem.scene_settings import default_speed, settings_from_scene
from pipeline.scene import load_scene
from pipeline.verification import Case, Catalogue

__all__ = ["run_cases", "CATALOGUE"]

ROOT = Path(__file__).resolve().parents[1]
MAX_PERIODS = 5          # the periodic state must come within this many screw periods
CATALOGUE = Catalogue(__name__, [
    Case("periodic_state_reached", "periods_to_periodic_state", 0.0, f"at most {MAX_PERIODS} screw periods from a "
         "cold start (rel_error: the excess over it, relative)"),
    *[Case("periodic_state_start_independent", q, tol, "the same nip marched from a cold start for 12 T_S (24 full)")
      for q, tol in (("ribbon_map", 0.03), ("mean_density_gap", 0.01), ("peak_pressure", 0.03))],
    Case("periodic_state_no_plug", "feed_zone_density_above_inlet", 0.05, "ρ_in: the feed zone's mean relative "
         "density over the last period minus ρ_in (absolute)"),
    Case("periodic_state_no_plug", "inlet_normal_stress", 0.0, "below 1 MPa (rel_error: the excess over it, "
         "relative)"),
    Case("periodic_state_mass_balance", "outflow_over_inflow", 0.01, "1: a whole period's outflow = its inflow"),
    Case("periodic_state_mass_balance", "clipped_and_moved_over_inflow", 0.005, "0: the density clip and the "
         "ceiling's moves, each a share of the inflow (absolute)"),
    Case("peak_pressure_die_curve", "peak_pressure_over_die_pressure", 0.2, "the die-curve axial stress at the mean "
         "ribbon density (fem.material.die; shear in the nip lowers the pressure a density needs)"),
])


_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


def _settings(quick: bool):
    scene = load_scene(ROOT / "scenes" / ("b050h_quick.yaml" if quick else "b050h_standard.yaml"))
    st = settings_from_scene(scene)
    return replace(st, t_end=3 * st.period, t_max=(MAX_PERIODS + 3) * st.period, fields_every=0)


def _runs(quick: bool):
    st = _settings(quick)
    f = uniform_inlet(default_speed(st))
    m = run_settings(st, f, progress="off")
    ref = run_settings(replace(st, t_end=(12 if quick else 24) * st.period, t_max=None), f, progress="off")
    return st, m, ref


def _last_map(st, m):
    s = m["_series"]
    n = int(round(st.period / st.flow.dt))
    return np.asarray(s["density_gap"], float)[-n:]


def run_cases(quick: bool = False) -> list[dict]:
    st, m, ref = _runs(quick)
    ps = m["periodic_state"]
    par = {"scene": "b050h_quick" if quick else "b050h_standard", "feed": "uniform, ribbon density 0.6",
           "inlet_angle_deg": m["inlet_plane"]["roll_angle_deg"], "n_cells": m["n_cells"],
           "dt_s": st.flow.dt, "cpu_time_march_s": ps["cpu_time_march_s"]}
    k = ps["periods_to_reach"] if ps["reached"] else float("inf")
    out = [_case("periodic_state_reached", "periods_to_periodic_state", "T_S", MAX_PERIODS, k, 0.0, par,
                 rel_error=max(0.0, (k - MAX_PERIODS) / MAX_PERIODS))]
    a, b = _last_map(st, m), _last_map(st, ref)
    par_ref = dict(par, reference_periods=ref["t_end_s"] / st.period)
    out.append(_case("periodic_state_start_independent", "ribbon_map", "-", 0.0,
                     float(np.linalg.norm(a - b) / np.linalg.norm(b)), 0.03, par_ref))
    out.append(_case("periodic_state_start_independent", "mean_density_gap", "-", ref["ribbon_density_mean"],
                     m["ribbon_density_mean"], 0.01, par_ref))
    out.append(_case("periodic_state_start_independent", "peak_pressure", "Pa", ref["peak_pressure_Pa"],
                     m["peak_pressure_Pa"], 0.03, par_ref))
    fz = m["feed_zone"]
    out.append(_case("periodic_state_no_plug", "feed_zone_density_above_inlet", "-", 0.0,
                     fz["rho_mean_last_period"] - fz["rho_in"], 0.05, dict(par, z_to_m=fz["z_to_m"],
                                                                          rho_max=fz["rho_max_last_period"])))
    s_in = m["inlet_normal_stress_Pa"]
    out.append(_case("periodic_state_no_plug", "inlet_normal_stress", "Pa", 1e6, s_in, 0.0, par,
                     rel_error=max(0.0, s_in / 1e6 - 1.0)))
    last = m["period_budget"][-1]
    out.append(_case("periodic_state_mass_balance", "outflow_over_inflow", "-", 1.0, last["outflow_over_inflow"],
                     0.01, par))
    cm = max(abs(last["clipped_over_inflow"]), abs(last.get("moved_over_inflow") or 0.0))
    out.append(_case("periodic_state_mass_balance", "clipped_and_moved_over_inflow", "-", 0.0, cm, 0.005,
                     dict(par, clipped=last["clipped_over_inflow"], moved=last.get("moved_over_inflow"))))
    dc = m["die_curve"]
    out.append(_case("peak_pressure_die_curve", "peak_pressure_over_die_pressure", "-", 1.0, dc["peak_over_die"],
                     0.2, dict(par, rho_gap=dc["rho_gap"], die_pressure_Pa=dc["die_pressure_at_rho_gap_Pa"])))
    return out
