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

Noise floor of the DEM outputs (a DEM rung-to-rung difference below it says nothing about the knob):

- *period split*: the base run's N_g gathering periods averaged one at a time (``inlet_vz``: the phase-resolved
  field; ``inlet_vz_mean``: its time mean over the phases, the steady part). For independent periods with
  scatter σ, two N-period means differ by √2 σ/√N, and two single periods by √2 σ, so the floor of an N-period
  comparison is  floor = mean_{i<j} ‖f_i − f_j‖ / (√N ‖f_ref‖)  (fields, N = cg.n_periods), and
  floor = √2 s(q_k) / (√N_g |q̄|) for the throughput (s the sample standard deviation of the per-period means);
  with N_g = 2 this rests on one pair and is itself uncertain by a factor of order 2;
- *seed*: the base scene rerun with another seed (another packing, the same physics): the ladder
  "realisation (seed)", whose error is the floor of an independent realisation, transient included.

DEM rows whose error is below the larger available floor of their output get the status ``below noise``. Results go to
``results/<scene>/study/accuracy_cost.csv`` with one log-log plot per stage; ``docs/notes/2026-12-accuracy-cost-tables.md`` is written
from the CSV by :func:`write_markdown`.
"""
from __future__ import annotations

import copy
import csv
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

__all__ = ["Rung", "Ladder", "ladders", "run_study", "write_markdown", "apply_overrides", "field_error",
           "noise_floor", "period_split_floor", "mark_noise", "guard_limit", "ribbon_map_error", "splice_docs",
           "doc_tag", "merge_ladders", "FIELDS", "STAGES"]

FIELDS = ["stage", "knob", "rung", "preset", "wall_time_s", "cpu_time_s", "load_avg", "output", "value", "error",
          "noise_floor", "status", "scene_diff"]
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
               [Rung(f"{n:g} T_S", {"fem.n_periods": n}) for n in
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
               [Rung("reference", {"fem.mesh.size": h_fem / 2, "fem.n_periods": 4 * n_fem})][quick:] + [
                Rung("standard", {"fem.n_periods": 4 * n_fem}, "standard"),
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
    from dem.timestep import HERTZ_FRACTION, RAYLEIGH_FRACTION, hertz_time, rayleigh_time

    p = scene.particles
    Y = float(p.youngs_modulus if youngs is None else youngs)
    r = p.radius * (1.0 - p.polydispersity)
    nu, rho = p.poisson, p.density
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    y_pp = Y / (2.0 * (1.0 - nu ** 2))
    y_pw = 1.0 / ((1.0 - nu ** 2) / Y + (1.0 - scene.walls.poisson ** 2) / scene.walls.youngs_modulus)
    t_h = min(hertz_time(m / 2.0, r / 2.0, y_pp, 1.0), hertz_time(m, r, y_pw, 1.0))
    return min(RAYLEIGH_FRACTION * rayleigh_time(r, rho, Y, nu), HERTZ_FRACTION * t_h)


# --------------------------------------------------------------------------------------------- outputs
def field_error(field: np.ndarray, ref: np.ndarray, mask: np.ndarray | None = None) -> float:
    """||f − f_ref||_2 / ||f_ref||_2 over the nodes where ``mask`` (default: all) is true."""
    f, g = np.asarray(field, float), np.asarray(ref, float)
    m = np.ones(g.shape, bool) if mask is None else np.asarray(mask, bool)
    den = float(np.sqrt(np.sum(g[m] ** 2)))
    return float(np.sqrt(np.sum((f[m] - g[m]) ** 2)) / den) if den > 0 else float("nan")


def phase_lag(times, inlet, response, period: float) -> float:
    """Lag of ``response`` behind ``inlet`` at the screw period T, in periods (0 ≤ lag < 1): each series is fitted
    by least squares with a + b sin(2πt/T) + c cos(2πt/T), i.e. a + A sin(2πt/T + φ), and lag = (φ_in − φ_resp)/2π
    mod 1 (the FEM output: the density at A behind the inlet mass rate, over the last third of the run)."""
    from fem.stage import periodic_stats   # the same fit as the A/B traces of metrics.json
    t = np.asarray(times, float)
    phi_in, phi_resp = (periodic_stats(t, np.asarray(y, float), period)["phase_rad"] for y in (inlet, response))
    return float(((phi_in - phi_resp) / (2 * np.pi)) % 1.0)


def phase_difference(a: float, b: float) -> float:
    """|a − b| on the circle of one period (phases in periods): at most 0.5 (the error of the phase_lag output,
    in periods, not relative)."""
    return float(abs((a - b + 0.5) % 1.0 - 0.5))


def _last_period(times, dens, period: float):
    """(phase t mod T, density rows) of the samples in the last screw period T of a ribbon map (nt, nx)."""
    t = np.asarray(times, float)
    sel = t > t[-1] - period * (1 - 1e-9)
    return np.mod(t[sel], period), np.asarray(dens, float)[sel]


def ribbon_map_error(rib, ref, period: float) -> float:
    """Relative L2 difference of two ribbon density maps ρ_gap(x, t*) over the last screw period T.

    ``rib``, ``ref``: (x, times, density_gap) of nip.h5. Each map's last period is taken by phase t* = t mod T
    (the CG inlet, hence the FEM's forcing, is periodic in t with period T, so maps of runs of different length are
    compared at the same screw phase); ``rib`` is interpolated linearly onto the reference's x nodes and
    (periodically) its phases:  e = ‖ρ − ρ_ref‖₂ / ‖ρ_ref‖₂ over the reference's (phase, x) samples."""
    xa, ta, da = rib
    xr, tr, dr = ref
    pa, Da = _last_period(ta, da, period)
    pr, Dr = _last_period(tr, dr, period)
    Dx = np.array([np.interp(xr, xa, row) for row in Da])                 # onto the reference's x
    order = np.argsort(pa)
    D = np.array([np.interp(pr, pa[order], Dx[order, j], period=period) for j in range(Dx.shape[1])]).T
    den = float(np.sqrt(np.sum(Dr ** 2)))
    return float(np.sqrt(np.sum((D - Dr) ** 2)) / den) if den > 0 else float("nan")


def extract_outputs(root: Path, period: float | None = None) -> dict[str, Any]:
    """The study outputs of one rung's results folder (whatever of them its files allow).

    ``period``: the screw period T (s), for the ribbon map's last period (default: a third of the FEM run)."""
    out: dict[str, Any] = {}
    tp = root / "dem" / "throughput.h5"
    if tp.exists():
        from .contracts.throughput import read_throughput

        d = read_throughput(tp)
        sel = d["phase"] == 3 if "phase" in d and np.any(d["phase"] == 3) else slice(len(d["times"]) // 2, None)
        rate = d["volume_rate"][sel]
        out["throughput"] = float(np.mean(rate[:, : min(4, rate.shape[1])]))
    fi = root / "cg" / "inlet_fields.h5"
    if fi.exists():
        from .contracts.inlet_fields import read_inlet_fields

        f = read_inlet_fields(fi)
        out["_inlet"] = f
        vx = np.array([np.mean(f.velocity[k, ..., 0][f.mask[k]]) if f.mask[k].any() else 0.0
                       for k in range(len(f.phase_times))])
        out["vx_amplitude"] = float((vx.max() - vx.min()) / 2) if len(vx) else float("nan")
    nip = root / "fem" / "nip.h5"
    if nip.exists():
        from .contracts.nip import read_nip

        n = read_nip(nip)
        last = n.times >= n.times[-1] - (n.times[-1] - n.times[0]) / 3 if len(n.times) > 1 else slice(None)
        out["peak_pressure"] = float(max(n.pressure_upper[last].max(), n.pressure_lower[last].max()))
        out["density_mean"] = float(n.density_gap[last].mean())
        dA = n.density_A[last]
        out["density_amplitude"] = float((dA.max() - dA.min()) / 2)
        T = float(period) if period else (n.times[-1] - n.times[0]) / 3
        if "mass_in" in n.extra and len(n.times[last]) >= 4:
            out["phase_lag"] = phase_lag(n.times[last], n.extra["mass_in"][last], dA, T)
        out["_ribbon"] = (np.asarray(n.x, float), np.asarray(n.times, float), np.asarray(n.density_gap, float))
        out["_period"] = T
        out["ribbon_map"] = float(_last_period(n.times, n.density_gap, T)[1].mean())   # its mean (value column)
    return out


def _phase_mean(f) -> np.ndarray:
    """Time mean over the phases of the phase-averaged v_z (where every phase is valid; 0 elsewhere)."""
    m = f.mask.all(0)
    return np.where(m, f.velocity[..., 2].mean(0), 0.0)


def _inlet_error(f, ref, mean: bool = False) -> float:
    """L2 error of the phase-averaged v_z field against the reference, on the reference grid (Keys transfer).

    ``mean``: of the time-mean field over the phases (``inlet_vz_mean``: the steady part, far less noisy)."""
    vz_ref = ref.velocity[..., 2]
    same = f.velocity.shape == ref.velocity.shape and np.allclose(f.x, ref.x) and np.allclose(f.y, ref.y)
    if mean and same:
        return field_error(_phase_mean(f), _phase_mean(ref), ref.mask.all(0) & f.mask.all(0))
    if same:
        return field_error(f.velocity[..., 2], vz_ref, ref.mask & f.mask)
    from coarse_grain.keys import interp2d  # the top floor may use a stage's transfer

    X, Y = np.meshgrid(ref.x, ref.y)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    vals = np.stack([interp2d(f.x, f.y, f.velocity[k, ..., 2], pts, outside="clamp").reshape(X.shape)
                     for k in range(f.velocity.shape[0])])
    if mean or vals.shape != vz_ref.shape:  # different phase counts: compare the time means
        return field_error(vals.mean(0), vz_ref.mean(0), ref.mask.all(0))
    return field_error(vals, vz_ref, ref.mask)


# --------------------------------------------------------------------------------------------- running
def _periods_rung(scene, n: int) -> Rung:
    """The rung of N phase-average periods; one period is below the harmonic fit's least window, so N = 1 uses the
    bins of eq. 3.11 (labelled so)."""
    if n < 2 and scene.cg.phase_method == "harmonic":
        return Rung(f"N={n} (bins)", {"cg.n_periods": n, "cg.phase_method": "bins", "fem.noise_band": False})
    return Rung(f"N={n}", {"cg.n_periods": n})


def _rung_scene(base_data: dict, rung: Rung, name: str):
    from .scene import parse_scene

    data = apply_overrides(base_data, rung.overrides)
    data["name"] = name
    data.setdefault("fem", {})["noise_band"] = False   # a rung measures an error, not the DEM noise: no extra FEM runs
    text = yaml.safe_dump(data, sort_keys=False)
    return parse_scene(data, f"<study rung {name}>", text), text


def _cpu_time() -> float:
    """CPU seconds of this process and its finished children (user + system)."""
    import resource

    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


def _write_rows(csv_path: Path, rows: list[dict]) -> None:
    """Write the CSV atomically (temp + rename), so a study stopped midway leaves a valid table."""
    tmp = csv_path.with_name(f".{csv_path.name}.tmp-{os.getpid()}")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, csv_path)


def _rung_rows(lad: Ladder, rung: Rung, i: int, outs: dict, ref_out: dict, timing: dict) -> list[dict]:
    rows = []
    for q in lad.outputs:
        if q in ("inlet_vz", "inlet_vz_mean"):
            if "_inlet" not in outs or "_inlet" not in ref_out:
                continue
            mean = q == "inlet_vz_mean"
            err = 0.0 if i == 0 else _inlet_error(outs["_inlet"], ref_out["_inlet"], mean=mean)
            vz = outs["_inlet"].velocity[..., 2]
            val = float(np.abs(_phase_mean(outs["_inlet"]) if mean else vz).max())
        elif q == "phase_lag":
            if q not in outs or q not in ref_out:
                continue
            val = outs[q]
            err = 0.0 if i == 0 else phase_difference(val, ref_out[q])
        elif q == "ribbon_map":
            if "_ribbon" not in outs or "_ribbon" not in ref_out:
                continue
            val = outs[q]
            err = 0.0 if i == 0 else ribbon_map_error(outs["_ribbon"], ref_out["_ribbon"], ref_out["_period"])
        else:
            if q not in outs or q not in ref_out:
                continue
            val = outs[q]
            err = abs(val - ref_out[q]) / abs(ref_out[q]) if ref_out[q] else float("nan")
        rows.append(dict(stage=lad.stage, knob=lad.knob, rung=rung.label, preset=rung.preset or "", **timing,
                         output=q, value=val, error=err, noise_floor="",
                         status="reference" if i == 0 else "ok"))
    return rows


def _flat(d: Any, pre: str = "") -> dict:
    if not isinstance(d, dict):
        return {pre: d}
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{pre}.{k}" if pre else str(k)))
    return out


def scene_diff(ran_yaml: Path, now_text: str) -> str:
    """The scene keys (``key=value it ran with``) where a finished rung's ``scene.yaml`` differs from the rung as the
    current base scene defines it (name and description ignored): a rung read back from an older scene says so."""
    if not ran_yaml.exists():
        return ""

    def resolved(text, where):
        # with the defaults of the present schema filled in: a key added since the rung ran (with a default that
        # keeps the old behaviour, e.g. fem.max_periods) is not a difference; an unparsable scene is compared raw
        from .scene import SceneError, parse_scene
        data = yaml.safe_load(text)
        try:
            return _flat(parse_scene(data, where, text).model_dump(mode="json"))
        except (SceneError, ValueError, TypeError):
            return _flat(data)

    a, b = resolved(ran_yaml.read_text(), str(ran_yaml)), resolved(now_text, "<rung>")
    keys = sorted(k for k in set(a) | set(b) if k not in ("name", "description") and a.get(k) != b.get(k))
    return "; ".join(f"{k}={a.get(k)}" for k in keys)


def _is_base(base_data: dict, rung: Rung) -> bool:
    """True when the rung's overrides leave the base scene unchanged (it is the base run)."""
    return apply_overrides(base_data, rung.overrides) == base_data


_CHAIN = {"dem": ["dem", "cg"], "cg": ["cg"], "fem": ["fem"], "pipeline": ["dem", "cg", "fem"]}


def _first_stage(overrides: dict) -> str:
    """The first stage a set of scene overrides changes ("fem" when none does)."""
    keys = list(overrides)
    if any(not k.startswith(("cg.", "fem.", "effects.fem.")) for k in keys):
        return "dem"
    return "cg" if any(k.startswith("cg.") for k in keys) else "fem"


def base_stage_timing(root: Path, stage: str) -> dict:
    """wall_time_s, cpu_time_s, load_avg of one stage of the base run in ``root``: from ``study/base_timing.json``
    (written when the study ran it), else Snakemake's ``benchmarks/<stage>.tsv`` (s, cpu_time, mean_load), else the
    stage's metrics.json wall time (CPU and load unknown: NaN)."""
    nan = float("nan")
    bt = root / "study" / "base_timing.json"
    rec = json.loads(bt.read_text()).get(stage) if bt.exists() else None
    if rec:
        return dict(wall_time_s=float(rec.get("wall_time_s", nan)), cpu_time_s=float(rec.get("cpu_time_s", nan)),
                    load_avg=float(rec.get("load_avg", nan)))
    tsv = root / "benchmarks" / f"{stage}.tsv"
    if tsv.exists():
        rows = list(csv.DictReader(open(tsv), delimiter="\t"))
        if rows:
            return dict(wall_time_s=float(rows[-1]["s"]), cpu_time_s=float(rows[-1].get("cpu_time", nan)),
                        load_avg=nan)
    met = root / stage / "metrics.json"
    wall = float(json.loads(met.read_text()).get("wall_time_s", nan)) if met.exists() else nan
    return dict(wall_time_s=wall, cpu_time_s=nan, load_avg=nan)


def _timing_of(root: Path, stages) -> tuple[float, float]:
    """(wall, CPU) seconds of the given stages of the base run in ``root``, or of a rung folder ``root`` (its
    ``rung.json`` covers its whole chain; ``stages`` ignored)."""
    if (root / "rung.json").exists():
        rec = json.loads((root / "rung.json").read_text())
        return float(rec["wall_time_s"]), float(rec["cpu_time_s"])
    t = [base_stage_timing(root, st) for st in stages]
    return sum(x["wall_time_s"] for x in t), sum(x["cpu_time_s"] for x in t)


def _plan(lad: Ladder, rung: Rung, root: Path, study: Path):
    """(stages to run, {upstream stage: folder to link}, (wall, CPU) of the reused upstream runs) of one rung, or
    None when a pipeline rung needs a DEM run that no DEM ladder rung in ``study`` holds (pipeline rungs never
    run the DEM themselves: the DEM ladders do)."""
    if lad.stage != "pipeline":
        up = {"dem": [], "cg": ["dem"], "fem": ["dem", "cg"]}[lad.stage]
        return _CHAIN[lad.stage], {u: root / u for u in up}, (0.0, 0.0)
    first = _first_stage(rung.overrides)
    if first == "fem":
        return ["fem"], {"dem": root / "dem", "cg": root / "cg"}, _timing_of(root, ["dem", "cg"])
    if first == "cg":
        return ["cg", "fem"], {"dem": root / "dem"}, _timing_of(root, ["dem"])
    dem_part = {k: v for k, v in rung.overrides.items() if not k.startswith(("cg.", "fem.", "effects.fem."))}
    want = json.loads(json.dumps(dem_part))
    for rec in sorted(study.glob("*__dem__*/rung.json")):
        r = json.loads(rec.read_text())
        if r.get("status") == "ok" and r.get("overrides") == want and (rec.parent / "dem" / "metrics.json").exists():
            cg_changed = any(k.startswith("cg.") for k in rung.overrides)
            chain = ["cg", "fem"] if cg_changed else ["fem"]
            src = {"dem": rec.parent / "dem"} | ({} if cg_changed else {"cg": rec.parent / "cg"})
            return chain, src, _timing_of(rec.parent, [])
    return None


def _base_done(root: Path, stage: str) -> bool:
    return all((root / st / "metrics.json").exists() for st in _CHAIN[stage])


def _reuse_base(root: Path, rroot: Path, stage: str, rung: Rung) -> dict:
    """Link the base run's outputs into the rung folder; timing from the stages' metrics.json (CPU time and load
    where the base run recorded them in ``root/study/base_timing.json``)."""
    rroot.mkdir(parents=True, exist_ok=True)
    for st in ("dem", "cg", "fem"):
        src, dst = root / st, rroot / st
        if src.exists() and not dst.exists():
            os.symlink(src.resolve(), dst, target_is_directory=True)
    t = [base_stage_timing(root, st) for st in _CHAIN[stage]]
    wall = sum(x["wall_time_s"] for x in t)
    cpu = sum(x["cpu_time_s"] for x in t)
    load = float(np.mean([x["load_avg"] for x in t]))
    return dict(overrides=rung.overrides, wall_time_s=wall, cpu_time_s=cpu, load_avg=load, status="ok",
                reused="base run")


def run_base_stage(stage: str, scene, root: Path, runner: Callable) -> None:
    """Run one stage of the base scene and record its CPU time and load in ``root/study/base_timing.json``."""
    t0, c0, l0 = time.perf_counter(), _cpu_time(), os.getloadavg()[0]
    runner(stage, scene, root)
    bt = root / "study" / "base_timing.json"
    bt.parent.mkdir(parents=True, exist_ok=True)
    rec = json.loads(bt.read_text()) if bt.exists() else {}
    rec[stage] = dict(wall_time_s=time.perf_counter() - t0, cpu_time_s=_cpu_time() - c0,
                      load_avg=0.5 * (l0 + os.getloadavg()[0]))
    bt.write_text(json.dumps(rec, indent=1) + "\n")


def _screw_period(scene) -> float | None:
    """T_S = 60/ω_S (s) of the scene's screw (the CG phase-average period), None where the device has none."""
    try:
        from coarse_grain.stage import settings_from_scene

        return float(settings_from_scene(scene).period)
    except Exception:  # noqa: BLE001 - a device without a screw: the ribbon map falls back to a third of the run
        return None


def run_study(scene, root: Path, stages=STAGES, quick: bool = False,
              runner: Callable | None = None, log=print, only: tuple[str, ...] | None = None,
              resume: bool = True, noise: bool = True) -> Path:
    """Run every ladder of ``stages``; write ``accuracy_cost.csv`` and the plots; return the CSV path.

    ``runner(stage, scene, rung_root)`` runs one stage (default: the CLI's stage runner). CG and FEM ladders reuse
    the upstream outputs of the base run (``root``), which must exist or are produced first. ``only``: run only the
    ladders whose knob contains one of these strings (finished rungs of the others are still read back into the
    CSV). ``resume``: a
    rung whose folder holds a finished ``rung.json`` with the same overrides is read back, not rerun. ``noise``:
    add the period-split noise floor of the base run (:func:`noise_floor`) when the DEM stage is studied. The CSV
    is rewritten after every rung.
    """
    from . import cli

    runner = runner or (lambda st, sc, rr: cli._run_stage(st, sc, rr))
    base_data = scene.model_dump(mode="json")
    period = _screw_period(scene)
    study = root / "study"
    study.mkdir(parents=True, exist_ok=True)
    csv_path = study / "accuracy_cost.csv"
    rows: list[dict] = []
    if "dem" in stages and noise:
        try:
            rows += noise_floor(scene, root, study / "noise")
        except Exception as exc:  # no base run, one gathering period, ...: the study runs on without it
            log(f"study: no period-split noise floor: {exc}")
    for lad in ladders(scene, quick):
        if lad.stage not in stages:
            continue
        selected = not only or any(o in lad.knob for o in only)   # others: only finished rungs are read back
        ref_out = None
        for i, rung in enumerate(lad.rungs):
            name = f"{scene.name}__{lad.stage}__{_slug(lad.knob)}__{_slug(rung.label)}"
            try:
                rscene, text = _rung_scene(base_data, rung, name)
            except ValueError as exc:
                log(f"study: rung {rung.label} of {lad.knob!r} is not a valid scene, skipped: {exc}")
                continue
            rroot = study / name
            done = rroot / "rung.json"
            prev = json.loads(done.read_text()) if resume and done.exists() else None
            if prev is not None and prev.get("overrides") != json.loads(json.dumps(rung.overrides)):
                prev = None
            if prev is None and not selected:
                continue
            if prev is None and _is_base(base_data, rung) and _base_done(root, lad.stage):
                prev = _reuse_base(root, rroot, lad.stage, rung)         # the base run is this rung: no rerun
                done.write_text(json.dumps(prev, indent=1, default=float) + "\n")
            if prev is None:
                plan = _plan(lad, rung, root, study)
                if plan is None:
                    log(f"study: rung {rung.label} of {lad.knob!r} skipped: no finished DEM ladder rung with its "
                        f"overrides {rung.overrides} in {study} (run the DEM ladders first)")
                    continue
                chain, sources, (up_wall, up_cpu) = plan
                rroot.mkdir(parents=True, exist_ok=True)
                (rroot / "scene.yaml").write_text(text)
                for up, src in sources.items():           # reuse the upstream outputs (base run or DEM rung)
                    dst = rroot / up
                    if not dst.exists() and src.exists():
                        os.symlink(src.resolve(), dst, target_is_directory=True)
                t0, c0, l0 = time.perf_counter(), _cpu_time(), os.getloadavg()[0]
                status = "ok"
                try:
                    for st in chain:
                        runner(st, rscene, rroot)
                except Exception as exc:  # a failing rung is a result too (e.g. the guard refused the dt)
                    log(f"study: rung {rung.label} of {lad.knob!r} failed: {exc}")
                    status = f"failed: {str(exc).splitlines()[0][:120]}"
                if status != "ok":       # a failed rung costs what it ran, not the pipeline it did not finish
                    up_wall = up_cpu = 0.0
                prev = dict(overrides=rung.overrides, wall_time_s=time.perf_counter() - t0 + up_wall,
                            cpu_time_s=_cpu_time() - c0 + up_cpu, load_avg=0.5 * (l0 + os.getloadavg()[0]),
                            status=status, ran=chain, reused={k: v.parent.name for k, v in sources.items()},
                            upstream_wall_time_s=up_wall, upstream_cpu_time_s=up_cpu)
                done.write_text(json.dumps(prev, indent=1, default=float) + "\n")
            timing = {k: prev[k] for k in ("wall_time_s", "cpu_time_s", "load_avg")}
            diff = scene_diff(rroot / "scene.yaml", text)
            if diff:
                log(f"study: rung {rung.label} of {lad.knob!r} ran with another scene: {diff}")
            if prev["status"] != "ok":
                rows.append(dict(stage=lad.stage, knob=lad.knob, rung=rung.label, preset=rung.preset or "",
                                 **timing, output="", value="", error="", noise_floor="", status=prev["status"],
                                 scene_diff=diff))
                _write_rows(csv_path, rows)
                continue
            outs = extract_outputs(rroot, period)
            missing = [r.label for r in lad.rungs[:i]] if ref_out is None else []
            if ref_out is None:
                ref_out, i = outs, 0
            new = _rung_rows(lad, rung, i, outs, ref_out, timing)
            for r in new:
                r["scene_diff"] = diff
            for r in new if missing else ():       # the finer rungs failed or were not run: say so
                r["status"] = f"reference ({', '.join(missing)} not available)"
            rows += new
            _write_rows(csv_path, mark_noise(rows))
            log(f"study: {lad.stage} {lad.knob} {rung.label}: {timing['wall_time_s']:.1f} s wall, "
                f"{timing['cpu_time_s']:.1f} s CPU, load {timing['load_avg']:.1f}")
    rows = mark_noise(rows)
    _write_rows(csv_path, rows)
    plot_study(csv_path, study, scene)
    return csv_path


# --------------------------------------------------------------------------------------------- noise floor
def _per_period_throughput(tp_path: Path, period: float) -> np.ndarray:
    """Mean throughput (planes z0..z3, as :func:`extract_outputs`) of each gathering period (m³/s)."""
    from .contracts.throughput import read_throughput

    d = read_throughput(tp_path)
    if "phase" not in d or not np.any(d["phase"] == 3):
        raise ValueError(f"{tp_path}: no gathering phase labelled")
    t = d["times"][d["phase"] == 3]
    rate = d["volume_rate"][d["phase"] == 3][:, : min(4, d["volume_rate"].shape[1])].mean(1)
    k = np.floor((t - t[0]) / period + 1e-9).astype(int)
    n = int(round((t[-1] - t[0]) / period)) or 1
    return np.array([rate[k == j].mean() for j in range(n) if np.any(k == j)])


def period_split_floor(singles: list, ref, n: int, mask=None) -> float:
    """mean_{i<j} ‖f_i − f_j‖₂ / (√n ‖f_ref‖₂): the expected relative L2 difference of two independent n-period
    means, from single-period fields ``singles`` (at least 2) with independent scatter."""
    f = [np.asarray(a, float) for a in singles]
    g = np.asarray(ref, float)
    m = np.ones(g.shape, bool) if mask is None else np.asarray(mask, bool)
    den = float(np.sqrt(np.sum(g[m] ** 2)))
    pairs = [(i, j) for i in range(len(f)) for j in range(i + 1, len(f))]
    if not pairs or den == 0:
        return float("nan")
    return float(np.mean([np.sqrt(np.sum((f[i][m] - f[j][m]) ** 2)) for i, j in pairs]) / (math.sqrt(n) * den))


def noise_floor(scene, root: Path, workdir: Path) -> list[dict]:
    """Period-split noise floor of the DEM outputs of the base run in ``root`` (see the module docstring).

    The CG stage is rerun on each single gathering period (its ``t_start``, ``n_periods = 1``) into ``workdir``.
    Returns CSV rows (knob ``noise floor``, status ``noise floor``)."""
    from dataclasses import replace

    from coarse_grain.stage import run_files, settings_from_scene
    from .contracts.inlet_fields import read_inlet_fields
    from .contracts.throughput import read_throughput

    dem = root / "dem"
    n_g = int(scene.dem.gathering_periods)
    if n_g < 2:
        raise ValueError(f"dem.gathering_periods = {n_g}: the period split needs at least 2 periods")
    base = settings_from_scene(scene)
    T = base.period
    d = read_throughput(dem / "throughput.h5")
    tg = d["times"][d["phase"] == 3]
    dtt = float(np.median(np.diff(d["times"])))
    t0 = float(tg[0] - dtt * (1 + 1e-6))
    c0, w0, l0 = _cpu_time(), time.perf_counter(), os.getloadavg()[0]
    fields = []
    for k in range(n_g):
        out = workdir / f"period_{k}"
        run_files(replace(base, n_periods=1, t_start=t0 + k * T), out, dem / "particles.h5", dem / "throughput.h5")
        fields.append(read_inlet_fields(out / "inlet_fields.h5"))
    timing = dict(wall_time_s=time.perf_counter() - w0, cpu_time_s=_cpu_time() - c0,
                  load_avg=0.5 * (l0 + os.getloadavg()[0]))
    ref = read_inlet_fields(root / "cg" / "inlet_fields.h5")
    n_cg = int(scene.cg.n_periods)
    mask = ref.mask.copy()
    for f in fields:
        mask &= f.mask
    floor_vz = period_split_floor([f.velocity[..., 2] for f in fields], ref.velocity[..., 2], n_cg, mask)
    mask_m = mask.all(0)
    floor_vzm = period_split_floor([f.velocity[..., 2].mean(0) for f in fields], ref.velocity[..., 2].mean(0), n_cg,
                                   mask_m)
    amp = []
    for f in fields:
        vx = np.array([np.mean(f.velocity[k, ..., 0][f.mask[k]]) if f.mask[k].any() else 0.0
                       for k in range(len(f.phase_times))])
        amp.append((vx.max() - vx.min()) / 2)
    ref_amp = extract_outputs(root).get("vx_amplitude", float("nan"))
    floor_amp = float(math.sqrt(2) * np.std(amp, ddof=1) / math.sqrt(n_cg) / abs(ref_amp))
    q = _per_period_throughput(dem / "throughput.h5", T)
    floor_q = float(math.sqrt(2) * np.std(q, ddof=1) / math.sqrt(len(q)) / abs(np.mean(q))) if len(q) > 1 \
        else float("nan")
    label = f"period split (N_g={n_g})"
    return [dict(stage="dem", knob="noise floor", rung=label, preset="", **timing, output=o, value=v, error=v,
                 noise_floor=v, status="noise floor")
            for o, v in (("throughput", floor_q), ("inlet_vz", floor_vz), ("inlet_vz_mean", floor_vzm),
                         ("vx_amplitude", floor_amp))]


def _is_floor_row(r: dict) -> bool:
    """A row that measures noise: the period split, the DEM seed rung, the seed rung carried through the FEM."""
    if r["status"].startswith("reference") or r["error"] in ("", None):
        return False
    return (r["stage"] == "dem" and r["knob"] in ("noise floor", SEED_KNOB)) or \
        (r["stage"] == "pipeline" and r["knob"] == DEM_THROUGH_FEM_KNOB and r["rung"].startswith("seed="))


def mark_noise(rows: list[dict]) -> list[dict]:
    """Set ``noise_floor`` on every DEM and pipeline rung row (the largest floor of its stage and output: period
    split, seed rung) and the status ``below noise`` where its error is below that floor."""
    floors: dict[tuple[str, str], float] = {}
    for r in rows:
        if _is_floor_row(r) and math.isfinite(float(r["error"])):
            key = (r["stage"], r["output"])
            floors[key] = max(floors.get(key, 0.0), float(r["error"]))
    out = []
    for r in rows:
        r = dict(r)
        key = (r["stage"], r["output"])
        if r["stage"] in ("dem", "pipeline") and r["knob"] != "noise floor" and key in floors:
            r["noise_floor"] = floors[key]
            if _is_floor_row(r):
                r["status"] = "noise floor"
            elif r["status"] in ("ok", "below noise") and r["error"] not in ("", None):
                r["status"] = "below noise" if float(r["error"]) < floors[key] else "ok"
        out.append(r)
    return out


def merge_ladders(dst_csv: Path, src_csv: Path, knobs: tuple[str, ...], out_csv: Path | None = None) -> Path:
    """Put the rows of the ladders whose knob contains one of ``knobs`` from the study CSV ``src_csv`` into the
    study CSV ``dst_csv`` (written to ``out_csv``, default ``dst_csv``; atomic) and return its path.

    For continuing one ladder of a finished study in another results folder: the selected ladders' rows of
    ``dst_csv`` are replaced, in place, by those of ``src_csv`` (a ladder new to ``dst_csv`` goes after the last row
    of its stage); every other row is kept as it is and where it is. Noise floors and ``below noise`` are then
    re-marked (:func:`mark_noise`) from the floor rows of the merged table, i.e. those of ``dst_csv`` unless a
    selected ladder is a floor (the seed)."""
    if not knobs:
        raise ValueError("merge_ladders: no knob given (e.g. 'wall representation')")
    dst, src = _read_csv(Path(dst_csv)), _read_csv(Path(src_csv))

    def sel(r):
        return r["knob"] != "noise floor" and any(k in r["knob"] for k in knobs)

    new = [r for r in src if sel(r)]
    if not new:
        raise ValueError(f"merge_ladders: {src_csv} has no rows of a ladder matching {list(knobs)}")
    groups = list(dict.fromkeys((r["stage"], r["knob"]) for r in new))
    out: list[dict] = []
    placed: set = set()
    for r in dst:
        key = (r["stage"], r["knob"])
        if key in groups:
            if key not in placed:
                out += [n for n in new if (n["stage"], n["knob"]) == key]
                placed.add(key)
            continue
        out.append(r)
    for key in groups:
        if key in placed:
            continue
        rows = [n for n in new if (n["stage"], n["knob"]) == key]
        last = max((i for i, r in enumerate(out) if r["stage"] == key[0]), default=len(out) - 1)
        out[last + 1:last + 1] = rows
    path = Path(out_csv) if out_csv else Path(dst_csv)
    _write_rows(path, mark_noise([{k: r.get(k, "") for k in FIELDS} for r in out]))
    return path


def _slug(s: str) -> str:
    """ASCII file-name part (scene names allow [A-Za-z0-9_.-] only)."""
    s = s.replace("Δ", "D").replace("α", "alpha").replace("ε", "eps")
    return "".join(c if (c.isascii() and c.isalnum()) or c in ".-" else "_" for c in s).strip("_")[:40]


def _read_csv(csv_path: Path) -> list[dict]:
    with open(csv_path) as fh:
        return list(csv.DictReader(fh))


def plot_study(csv_path: Path, outdir: Path, scene) -> list[Path]:
    """One log-log plot per stage: error against wall time, one series per knob and output, presets marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in _read_csv(csv_path) if r["error"] not in ("", "nan")]
    paths = []
    for stage in STAGES:
        sr = [r for r in rows if r["stage"] == stage and not r["status"].startswith("reference")
              and r["knob"] != "noise floor"]
        if not sr:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        floors = {r["output"]: float(r["noise_floor"]) for r in sr if r.get("noise_floor") not in ("", None)}
        for k, (q, fl) in enumerate(sorted(floors.items())):
            ax.axhline(max(fl, 1e-6), color=f"C{k}", ls=":", lw=1)
            ax.annotate(f"noise floor {q}", (0.01, max(fl, 1e-6)), xycoords=("axes fraction", "data"), fontsize=6,
                        color=f"C{k}", va="bottom")
        knobs = sorted({r["knob"] for r in sr})
        outputs = sorted({r["output"] for r in sr})
        for key in sorted({(r["knob"], r["output"]) for r in sr}):
            pts = [r for r in sr if (r["knob"], r["output"]) == key]
            t = [_cost(r) for r in pts]
            e = [max(float(r["error"]), 1e-6) for r in pts]
            # colour: the output; marker and line: the knob
            k = knobs.index(key[0])
            ax.plot(t, e, marker="osD^vP*X"[k % 8], ls=("-", "--", "-.", ":")[k % 4],
                    color=f"C{outputs.index(key[1]) % 10}", label=f"{key[0]}: {key[1]}")
            for r, ti, ei in zip(pts, t, e):
                ax.annotate(r["rung"], (ti, ei), fontsize=6, xytext=(3, 3), textcoords="offset points")
                if r["preset"]:
                    ax.plot(ti, ei, "k*", ms=12, mfc="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(("CPU time of the whole pipeline" if stage == "pipeline" else "CPU time of the rung")
                      + " [s] (= wall time on one idle core)")
        ax.set_ylabel("error against the finest rung [-]\n(relative; phase_lag: in screw periods)"
                      if any(r["output"] == "phase_lag" for r in sr) else "relative error against the finest rung [-]")
        ax.set_title(f"{stage}: accuracy against cost ({scene.name}, {scene.fidelity}); ☆ preset"
                     + ("; dotted: noise floor" if floors else ""), fontsize=9)
        # two short legends outside the axes (they covered the points): colour = output, marker and line = knob
        from matplotlib.lines import Line2D
        by_output = [Line2D([], [], color=f"C{i % 10}", lw=2, label=o) for i, o in enumerate(outputs)]
        by_knob = [Line2D([], [], color="0.3", marker="osD^vP*X"[i % 8], ls=("-", "--", "-.", ":")[i % 4],
                          label=kn) for i, kn in enumerate(knobs)]
        first = ax.legend(handles=by_output, title="output (colour)", fontsize=7, title_fontsize=7,
                          loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.add_artist(first)
        ax.legend(handles=by_knob, title="knob (marker, line)", fontsize=7, title_fontsize=7, loc="lower left",
                  bbox_to_anchor=(1.01, 0.0))
        ax.grid(True, which="both", alpha=0.3)
        p = outdir / f"accuracy_cost_{stage}.png"
        fig.savefig(p, dpi=120, bbox_inches="tight")
        plt.close(fig)
        paths.append(p)
    return paths


def _cost(r) -> float:
    c = r.get("cpu_time_s", "")
    return float(c) if c not in ("", None) and math.isfinite(float(c)) else float(r["wall_time_s"])


def _fmt(v, spec):
    return format(float(v), spec) if v not in ("", None) and str(v) != "nan" else ""


def write_markdown(csv_path: Path, md_path: Path, scene, tolerance: float = 0.05, title: str | None = None,
                   intro: str = "") -> Path:
    """Write the accuracy-cost table and the cheapest rung within ``tolerance`` per knob (the data's preset).

    A knob/output whose noise floor exceeds the tolerance is listed as not resolvable instead."""
    rows = _read_csv(csv_path)
    lines = [f"# {title or 'Accuracy against cost'}", "",
             f"Generated by `rollcomp study accuracy-cost` on scene `{scene.name}` (fidelity {scene.fidelity}); "
             f"errors are relative to the finest rung of each ladder (see `pipeline/study.py`); `below noise`: the "
             f"error is below the noise floor of that DEM output, so it does not measure the knob.", ""]
    if intro:
        lines += [intro, ""]
    lines += ["| stage | knob | rung | wall [s] | CPU [s] | load | output | value | error | noise floor | status |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['stage']} | {r['knob']} | {r['rung']} | {_fmt(r['wall_time_s'], '.1f')} | "
                     f"{_fmt(r.get('cpu_time_s', ''), '.1f')} | {_fmt(r.get('load_avg', ''), '.1f')} | "
                     f"{r['output']} | {_fmt(r['value'], '.4g')} | {_fmt(r['error'], '.2e')} | "
                     f"{_fmt(r.get('noise_floor', ''), '.2e')} | {r['status']}"
                     + (f" (ran with {r['scene_diff']})" if r.get("scene_diff") else "") + " |")
    lines += ["", f"## Cheapest rung (CPU time) within {tolerance:.0%} of the reference, per knob and output", ""]
    for key in sorted({(r["stage"], r["knob"], r["output"]) for r in rows if r["output"]}):
        if key[1] in ("noise floor", SEED_KNOB):
            continue
        kr = [r for r in rows if (r["stage"], r["knob"], r["output"]) == key and r["error"] not in ("", "nan")]
        fl = [float(r["noise_floor"]) for r in kr if r.get("noise_floor") not in ("", None)]
        if fl and max(fl) > tolerance:
            lines.append(f"- {key[0]} / {key[1]} / {key[2]}: not resolvable (noise floor {max(fl):.1e} > "
                         f"{tolerance:.0%})")
            continue
        ok = [r for r in kr if float(r["error"]) <= tolerance]
        if ok:   # cost: the CPU time where recorded (wall times depend on the machine's load)
            best = min(ok, key=_cost)
            lines.append(f"- {key[0]} / {key[1]} / {key[2]}: **{best['rung']}** "
                         f"({_cost(best):.1f} s CPU, error {float(best['error']):.1e})")
    md_path.parent.mkdir(parents=True, exist_ok=True)
    md_path.write_text("\n".join(lines) + "\n")
    return md_path


# --------------------------------------------------------------------------------------------- docs
def doc_tag(scene) -> str:
    """Short name of a scene in docs/img file names: ``b050h_quick`` → ``quick``."""
    return scene.name.removeprefix("b050h_")


def _markers(scene) -> tuple[str, str]:
    return (f"<!-- BEGIN GENERATED {scene.name}: rollcomp study accuracy-cost --splice; edits here are overwritten -->",
            f"<!-- END GENERATED {scene.name} -->")


def _pipeline_summary(rows: list[dict]) -> list[str]:
    """The end-to-end table: per pipeline rung the whole pipeline's CPU time and the ribbon outputs' errors."""
    pr = [r for r in rows if r["stage"] == "pipeline" and r["output"]]
    if not pr:
        return []
    out = ["| ladder | rung | pipeline CPU [s] | pipeline wall [s] | load | ribbon map ‖Δρ‖/‖ρ‖ | mean ρ_gap | "
           "Δ mean ρ_gap | Δ peak pressure | noise floor (map) | status (map) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for key in dict.fromkeys((r["knob"], r["rung"]) for r in pr):
        kr = {r["output"]: r for r in pr if (r["knob"], r["rung"]) == key}
        m = kr.get("ribbon_map", {})
        d = kr.get("density_mean", {})
        p = kr.get("peak_pressure", {})
        any_r = next(iter(kr.values()))
        out.append(f"| {key[0]} | {key[1]} | {_fmt(any_r.get('cpu_time_s', ''), '.0f')} | "
                   f"{_fmt(any_r['wall_time_s'], '.0f')} | {_fmt(any_r.get('load_avg', ''), '.1f')} | "
                   f"{_fmt(m.get('error', ''), '.3f')} | {_fmt(d.get('value', ''), '.3f')} | "
                   f"{_fmt(d.get('error', ''), '.3f')} | {_fmt(p.get('error', ''), '.3f')} | "
                   f"{_fmt(m.get('noise_floor', ''), '.3f')} | {m.get('status', '')} |")
    return out


def splice_docs(csv_path: Path, doc_path: Path, scene, img_dir: Path | None = None, plots_dir: Path | None = None,
                tolerance: float = 0.05) -> Path:
    """Write this scene's generated part of ``doc_path`` (the doc's hand-written reading stays untouched).

    Copies the CSV and the stage plots to ``img_dir`` (default ``doc_path.parent/img``) as
    ``accuracy_cost_<tag>.csv`` / ``accuracy_cost_<tag>_<stage>.png`` (plots drawn from the CSV when
    ``plots_dir`` lacks them), and replaces the text between this scene's BEGIN/END GENERATED markers (appended at the
    end when absent) with: the plots, the end-to-end table, the full table and the cheapest rung within
    ``tolerance`` per knob and output. Atomic (temp + rename)."""
    import shutil

    doc_path = Path(doc_path)
    img_dir = Path(img_dir) if img_dir else doc_path.parent / "img"
    img_dir.mkdir(parents=True, exist_ok=True)
    tag = doc_tag(scene)
    csv_dst = img_dir / f"accuracy_cost_{tag}.csv"
    if Path(csv_path).resolve() != csv_dst.resolve():
        shutil.copyfile(csv_path, csv_dst)
    tmpdir = img_dir / f".plots-{os.getpid()}"
    tmpdir.mkdir(exist_ok=True)
    try:
        drawn = {p.stem.removeprefix("accuracy_cost_"): p for p in plot_study(csv_dst, tmpdir, scene)}
        for stage, p in drawn.items():
            src = Path(plots_dir) / p.name if plots_dir and (Path(plots_dir) / p.name).exists() else p
            shutil.copyfile(src, img_dir / f"accuracy_cost_{tag}_{stage}.png")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    rows = _read_csv(csv_dst)
    rel = os.path.relpath(img_dir, doc_path.parent)
    md_tmp = img_dir / f".table-{os.getpid()}.md"
    write_markdown(csv_dst, md_tmp, scene, tolerance)
    table = [("#### " + ln[3:] + " (generated)") if ln.startswith("## ") else ln
             for ln in md_tmp.read_text().splitlines()[4:]]   # without the title and the generic intro line
    md_tmp.unlink()
    begin, end = _markers(scene)
    body = [begin, "",
            f"Generated from [{rel}/{csv_dst.name}]({rel}/{csv_dst.name}) ({len(rows)} rows) by "
            f"`rollcomp study accuracy-cost scenes/{scene.name}.yaml --splice {doc_path.name}` "
            "(`snakemake accuracy_cost_docs`). Times: CPU seconds of the process (wall times depend on the load, "
            "given with the load average).", ""]
    body += [" ".join(f"![{st}]({rel}/accuracy_cost_{tag}_{st}.png)" for st in STAGES if st in drawn), ""]
    summ = _pipeline_summary(rows)
    if summ:
        body += ["#### End to end: the ribbon density map (generated)", "",
                 "Ribbon map error: ‖ρ_gap − ρ_gap,ref‖₂/‖ρ_gap,ref‖₂ over the roll width × the phases of the last "
                 "screw period (`ribbon_map_error`); pipeline times include the reused DEM and CG runs.", ""]
        body += summ + [""]
    body += ["#### All rungs (generated)", ""] + table + ["", end]
    text = doc_path.read_text() if doc_path.exists() else "# Accuracy against cost\n"
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        tail = rest.split(end, 1)[1]
        text = head + "\n".join(body) + tail
    else:
        text = text.rstrip("\n") + "\n\n" + "\n".join(body) + "\n"
    tmp = doc_path.with_name(f".{doc_path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, doc_path)
    return doc_path
