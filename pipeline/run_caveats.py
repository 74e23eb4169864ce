"""What a run cannot claim, read off its stages' metrics.json and its fidelity: the report states these caveats
(``pipeline.report``) and the figure notes repeat those of the stages a figure is drawn from
(``pipeline.figures.caveats``)."""
from __future__ import annotations

__all__ = ["caveats"]


def caveats(scene, metrics: dict) -> list[str]:
    """What this run cannot claim, read off its own metrics and fidelity (the report states them)."""
    out = []
    dem, cg, fem = metrics.get("dem", {}), metrics.get("cg", {}), metrics.get("fem", {})
    if scene.fidelity != "paper":
        out.append(f"Fidelity '{scene.fidelity}': the departures from the thesis listed in the scene description "
                   "apply; compare magnitudes with the thesis only through docs/accuracy-cost.md.")
    if dem and dem.get("steady_reached") is False:
        out.append("The DEM did not reach the steady-state criterion (eq. 3.9) within its transient budget; the "
                   "data were gathered anyway.")
    spread = dem.get("continuity_rel_spread_z0_z3")
    if isinstance(spread, (int, float)) and spread > 0.05:
        out.append(f"DEM throughput differs by {100 * spread:.0f} % between z0 and z3 (continuity needs < 5 %): "
                   "the device was still filling or emptying.")
    fr = cg.get("flux_ratio")
    if isinstance(fr, (int, float)) and abs(fr - 1) > 0.02:
        out.append(f"CG flux over the grid is {fr:.2f} of the crossing count over the whole plane: the CG square "
                   "does not cover the whole outlet section (or the window is too short).")
    mb = fem.get("mass_balance_rel_error")
    qi = fem.get("mass_in_last_period")
    stored, clipped = fem.get("mass_storage_rate_last_period"), fem.get("mass_clipped_rate_last_period")
    tol = 0.01     # fem.periodic_tolerance's default, the stage's periodic-state criterion
    ps = fem.get("periodic_state") or {}
    if all(isinstance(v, (int, float)) for v in (qi, stored, clipped)) and qi:
        if ps.get("reached") is False or ("reached" not in ps and abs(stored) > tol * qi):
            how = ("(fem.max_periods was reached first)" if ps.get("requested")
                   else "(set fem.max_periods to march on to it; the run resumes from its checkpoint)")
            out.append(f"The FEM nip has not reached its periodic state {how}: it stored {100 * stored / qi:.2g} % "
                       f"of its inflow in the last screw period; pressures and densities are transient values.")
        if clipped > 0.01 * qi:                       # the stage's clip message threshold (fem/stage.py)
            out.append(f"The FEM density clip removed {100 * clipped / qi:.0f} % of the inflow in the last period: "
                       "the powder jams at the density ceiling and the outflow is not the inflow.")
        moved = fem.get("mass_moved_rate_last_period")
        if isinstance(moved, (int, float)) and moved > 0.01 * qi:    # the stage's message threshold
            out.append(f"The FEM's mass-conserving density ceiling moved {100 * moved / qi:.0f} % of the inflow in "
                       "the last period to neighbouring nodes: the powder is pressed against full density (a "
                       "compaction front or a jam); the mass is kept, but where it sits near the ceiling is the "
                       "limiter's choice, not the flow's (docs/fem-flow.md, \"The ceiling\").")
    elif isinstance(mb, (int, float)) and mb > 0.01:
        out.append(f"FEM mass in and out differ by {100 * mb:.0f} % over the last period: the nip has not reached "
                   "its periodic state; pressures and densities are transient values.")
    return out
