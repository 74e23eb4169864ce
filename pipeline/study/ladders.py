"""The fidelity ladders of a scene: per stage, one knob varied over rungs (scene overrides), finest rung first."""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["Rung", "Ladder", "ladders", "apply_overrides", "guard_limit", "STAGES", "SEED_KNOB", "PRESET_KNOB",
           "DEM_THROUGH_FEM_KNOB", "FEM_OUTPUTS", "PIPELINE_OUTPUTS"]

SEED_KNOB = "realisation (seed)"

PRESET_KNOB = "preset (end to end)"

DEM_THROUGH_FEM_KNOB = "DEM knob through the FEM"

FEM_OUTPUTS = ("peak_pressure", "density_mean", "density_amplitude", "phase_lag", "ribbon_map")

PIPELINE_OUTPUTS = ("ribbon_map", "density_mean", "peak_pressure")

STAGES = ("dem", "cg", "fem", "pipeline")



@dataclass
class Rung:
    label: str
    overrides: dict[str, Any]
    preset: str | None = None      # "quick" | "standard" | "paper" when this rung is a recommended preset's value



@dataclass
class Ladder:
    stage: str                     # the stage whose knob varies ("dem", "cg", "fem")
    knob: str                      # what varies (for the plots and the table)
    rungs: list[Rung]              # finest first: rungs[0] is the reference
    outputs: tuple[str, ...]
    notes: str = ""



def apply_overrides(data: dict, overrides: dict[str, Any]) -> dict:
    """Return a deep copy of a scene mapping with dotted-key ``overrides`` set (``"dem.dt": 1e-5``)."""
    out = copy.deepcopy(data)
    for key, value in overrides.items():
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return out



def ladders(scene, quick: bool = False) -> list[Ladder]:
    """The fidelity ladders of a scene, finest rung first. ``quick`` keeps two or three rungs per ladder."""
    r = scene.particles.radius
    dt0 = scene.dem.dt
    Y0 = scene.particles.youngs_modulus
    h_fem, n_fem = scene.fem.mesh.size, scene.fem.n_periods
    out = [
        Ladder("dem", SEED_KNOB, [Rung(f"seed={scene.seed}", {}), Rung(f"seed={scene.seed + 1}",
                                                                       {"seed": scene.seed + 1})],
               ("throughput", "inlet_vz", "inlet_vz_mean", "vx_amplitude"),
               "The same scene with another seed: the rung-to-rung noise floor of the DEM outputs."),
        Ladder("dem", "time step dt", [Rung(f"dt={dt0 * f:.2g}", {"dem.dt": dt0 * f}, "quick" if f == 1 else None)
                                       for f in ((0.25, 0.5, 1.0) if not quick else (0.5, 1.0))],
               ("throughput", "inlet_vz", "inlet_vz_mean", "vx_amplitude")),
        Ladder("dem", "Young's modulus (dt scaled with the guard)",
               [Rung(f"Y={Y:.0e}", _youngs_overrides(scene, Y))
                for Y in (_youngs_decades(Y0) if not quick else (Y0 * 10, Y0))],
               ("throughput", "inlet_vz", "inlet_vz_mean", "vx_amplitude"),
               "Softer particles allow a larger dt: every rung runs at the base dt's fraction of the time-step "
               "guard min(0.6 t_R, 0.15 t_H) (t_H ~ Y^-2/5 binds on quick, t_R ~ Y^-1/2 above ~1e9 Pa). The full "
               "ladder climbs by decades from the scene's Y to the thesis' 1e10 Pa (Table 3.2), the reference."),
        Ladder("dem", "particle radius", [Rung(f"r={r * f * 1e3:.2f}mm", {"particles.radius": r * f})
                                          for f in ((0.8, 0.9, 1.0) if not quick else (0.9, 1.0))],
               ("throughput", "inlet_vz", "inlet_vz_mean", "vx_amplitude"),
               "Larger particles than the scene's do not pass the blade-casing clearance."),
        Ladder("dem", "wall representation", [Rung("analytic", {"effects.dem.walls": "analytic"}),
                                              Rung("mesh", {"effects.dem.walls": "mesh"})],
               ("throughput", "inlet_vz", "inlet_vz_mean", "vx_amplitude")),
        Ladder("cg", "CG width Δ/r_P", [Rung(f"Δ={f}r", {"cg.width_factor": f}, "paper" if f == 2.5 else None)
                                        for f in ((2.0, 2.5, 3.0, 3.5) if not quick else (2.5, 3.5))],
               ("inlet_vz", "inlet_vz_mean"),
               "The reference is the smallest Δ that satisfies eq. 3.10 (the finest resolution)."),
        Ladder("cg", "grid nodes", [Rung(f"{nx}x{ny}", {"cg.grid.nx": nx, "cg.grid.ny": ny})
                                    for nx, ny in ((39, 25), (29, 19), (23, 15)) if not quick or nx != 29],
               ("inlet_vz", "inlet_vz_mean")),
        Ladder("cg", "periods N", [_periods_rung(scene, n) for n in
                                   sorted({max(scene.cg.n_periods, 2), 2, 1} if not quick else {2, 1}, reverse=True)
                                   if n <= scene.dem.gathering_periods],
               ("inlet_vz", "inlet_vz_mean"), "Noise of the phase average falls as 1/sqrt(N)."),
        Ladder("fem", "mesh size", [Rung(f"h={h * 1e3:.1f}mm", {"fem.mesh.size": h}) for h in
                                    ((scene.fem.mesh.size / 2, scene.fem.mesh.size / 1.4, scene.fem.mesh.size)
                                     if not quick else (scene.fem.mesh.size / 1.4, scene.fem.mesh.size))],
               FEM_OUTPUTS),
        Ladder("fem", "time steps per period", [Rung(f"{n}/T_S", {"fem.steps_per_period": n}) for n in
                                                ((48, 24, 12) if not quick else (24, 12))],
               FEM_OUTPUTS),
        Ladder("fem", "regularising strain rate ε̇0", [Rung(f"eps0={e:.2g}", {"fem.strain_rate_reg": e}) for e in
                                                      ((scene.fem.strain_rate_reg * f for f in (1, 2, 4)) if not quick
                                                       else (scene.fem.strain_rate_reg * f for f in (1, 4)))],
               FEM_OUTPUTS),
        Ladder("fem", "simulated periods",
               [Rung(f"periodic (≤ {16 * n_fem:g} T_S)", {"fem.n_periods": 8 * n_fem,
                                                           "fem.max_periods": 16 * n_fem})][quick:] +
               [Rung(f"{n:g} T_S", {"fem.n_periods": n, "fem.max_periods": None}) for n in
                ((8 * n_fem, 4 * n_fem, 2 * n_fem, n_fem) if not quick else (2 * n_fem, n_fem))],
               FEM_OUTPUTS,
               "Is the nip in its periodic state at the end of the run? (outputs are taken over the last third; "
               "the ribbon map over the last screw period). The reference marches on from 8 n until the stored "
               "mass changes by less than 1 % of the inflow over a period (fem.max_periods = 16 n); 4 n is the "
               "standard preset's FEM."),
        Ladder("fem", "DPC transition α", [Rung(f"alpha={a}", {"fem.alpha": a}) for a in (0.01, 0.03, 0.05)],
               FEM_OUTPUTS),
        # the whole pipeline: the ribbon density map at the gap (x across the roll width × phase of the last screw
        # period) against wall time; times of these rows are the whole pipeline's (reused upstream runs included)
        Ladder("pipeline", PRESET_KNOB,
               [Rung("reference", {"fem.mesh.size": h_fem / 2, "fem.n_periods": 4 * n_fem,
                                   "fem.max_periods": None})][quick:] + [
                Rung("standard", {"fem.n_periods": 4 * n_fem, "fem.max_periods": None}, "standard"),
                Rung("quick", {}, "quick")],
               PIPELINE_OUTPUTS,
               "FEM fidelity of the presets on this scene's DEM run (the DEM part of a preset is the knob below): "
               "reference h/2 and 4 n periods, standard 4 n periods (the nip's transient is the largest FEM error "
               "measured on quick), quick the scene; ``quick`` ladders leave out the reference."),
        Ladder("pipeline", DEM_THROUGH_FEM_KNOB,
               [Rung("scene", {}), Rung(f"seed={scene.seed + 1}", {"seed": scene.seed + 1}),
                Rung(f"dt={dt0 * 0.5:.2g}", {"dem.dt": dt0 * 0.5}),
                Rung(f"Y={Y0 * 10:.0e}", _youngs_overrides(scene, Y0 * 10)),
                Rung("mesh walls", {"effects.dem.walls": "mesh"})],
               PIPELINE_OUTPUTS,
               "Each DEM ladder's rung (reused, never rerun here) through the scene's CG and FEM: what a DEM knob "
               "moves in the ribbon; the seed rung is the noise floor of these outputs."),
    ]
    return [lad for lad in out if len(lad.rungs) >= 2]



THESIS_YOUNGS = 1.0e10    # Pa, Young's modulus of the thesis' particles (Table 3.2)



def _youngs_decades(Y0: float) -> list[float]:
    """Y0 and the decades above it up to THESIS_YOUNGS (at least Y0 and 10 Y0), stiffest first."""
    ys = [Y0]
    while ys[-1] * 10 <= THESIS_YOUNGS * (1 + 1e-9) or len(ys) < 2:
        ys.append(ys[-1] * 10)
    return ys[::-1]



def _youngs_overrides(scene, Y: float) -> dict:
    """Young's modulus Y with dt at the base dt's fraction of the time-step guard (3 significant digits)."""
    dt = scene.dem.dt * guard_limit(scene, Y) / guard_limit(scene, scene.particles.youngs_modulus)
    return {"particles.youngs_modulus": Y, "dem.dt": float(f"{dt:.3g}")}



def guard_limit(scene, youngs: float | None = None) -> float:
    """The DEM time-step guard min(0.6 t_R, 0.15 t_H) (s) of the scene's smallest particle (r (1 − polydispersity))
    with Young's modulus ``youngs`` (default the scene's), at v_max = 1 m/s (dem/timestep.py, docs/dem-engine.md):
    t_R = π r sqrt(ρ/G)/(0.1631 ν + 0.8766), t_H = 2.87 (m*²/(R* Y*² v))^(1/5) over particle–particle
    (R* = r/2, m* = m/2, Y* = Y/(2(1 − ν²))) and particle–wall (R* = r, m* = m) pairs."""
    from dem.timestep import HERTZ_FRACTION, RAYLEIGH_FRACTION, hertz_time, rayleigh_time  # dem loads numba

    p = scene.particles
    Y = float(p.youngs_modulus if youngs is None else youngs)
    r = p.radius * (1.0 - p.polydispersity)
    nu, rho = p.poisson, p.density
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    y_pp = Y / (2.0 * (1.0 - nu ** 2))
    y_pw = 1.0 / ((1.0 - nu ** 2) / Y + (1.0 - scene.walls.poisson ** 2) / scene.walls.youngs_modulus)
    t_h = min(hertz_time(m / 2.0, r / 2.0, y_pp, 1.0), hertz_time(m, r, y_pw, 1.0))
    return min(RAYLEIGH_FRACTION * rayleigh_time(r, rho, Y, nu), HERTZ_FRACTION * t_h)



def _periods_rung(scene, n: int) -> Rung:
    """The rung of N phase-average periods; one period is below the harmonic fit's least window, so N = 1 uses the
    bins of eq. 3.11 (labelled so)."""
    if n < 2 and scene.cg.phase_method == "harmonic":
        return Rung(f"N={n} (bins)", {"cg.n_periods": n, "cg.phase_method": "bins", "fem.noise_band": False})
    return Rung(f"N={n}", {"cg.n_periods": n})
