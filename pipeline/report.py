"""``results/<scene>/report.md`` (and ``report.html``): figures, key metrics and provenance of one scene's run."""
from __future__ import annotations

import html
import json
from pathlib import Path

from .atomic import write_text
from .figures import write_index
from .provenance import git_commit, package_version, utc_now
from .run_caveats import caveats  # re-exported: moved out (report <-> figures cycle)

__all__ = ["write_report", "KEY_METRICS"]

#: (stage, metric key, label, unit) shown first when present; every other metric follows in its stage's table
KEY_METRICS = (
    ("dem", "steady_reached", "steady state reached", ""),
    ("dem", "steady_time_after_transient", "steady state reached after the transient began", "s"),
    ("dem", "mean_volume_rate_gathering", "mean volume throughput per plane z0..z4 (gathering)", "m^3/s"),
    ("dem", "continuity_rel_spread_z0_z3", "throughput spread over z0..z3", "-"),
    ("dem", "mean_vz_inlet_gathering", "mean inlet v_z at z1 (gathering)", "m/s"),
    ("dem", "particles_final", "particles in the device at the end", ""),
    ("dem", "max_overlap_pp_frac", "largest particle-particle overlap / r", "-"),
    ("cg", "inlet_vz_range", "inlet v_z range of the phase-averaged field", "m/s"),
    ("cg", "flux_ratio", "CG mass flux over the grid / crossings over the whole plane", "-"),
    ("fem", "peak_pressure_Pa", "peak roll pressure", "Pa"),
    ("fem", "ribbon_density_mean", "ribbon relative density, mean", "-"),
    ("fem", "density_A", "ribbon density at A (mean, amplitude, phase)", "-"),
    ("fem", "density_B", "ribbon density at B (mean, amplitude, phase)", "-"),
    ("fem", "pressure_A", "peak pressure at A (mean, amplitude, phase)", "Pa"),
    ("fem", "nip_angle_deg", "nip angle", "deg"),
    ("fem", "mass_balance_rel_error", "mass in/out mismatch over the last period", "-"),
)


def _load_metrics(root: Path) -> dict[str, dict]:
    out = {}
    for stage in ("dem", "cg", "fem"):
        p = root / stage / "metrics.json"
        if p.exists():
            try:
                out[stage] = json.loads(p.read_text())
            except json.JSONDecodeError as exc:
                out[stage] = {"error": f"unreadable metrics.json: {exc}"}
    return out


def _pct(v) -> str:
    return f"{100 * v:.2g} %" if isinstance(v, (int, float)) else "n/a"


def nip_state_lines(metrics: dict) -> list[str]:
    """The report's section on the FEM's domain and periodic state (metrics.json ``inlet_plane``,
    ``periodic_state``, ``feed_zone``, ``domain_mass``, ``die_curve``); every number read from the metrics."""
    fem = metrics.get("fem", {})
    ps, ip = fem.get("periodic_state") or {}, fem.get("inlet_plane") or {}
    if not ps:
        return []
    out = ["## The nip's periodic state", ""]
    if ip.get("carried_from_cg_plane"):
        out.append(f"Departure from the thesis: the FEM inlet lies on the rolls at the roll angle "
                   f"{ip['roll_angle_deg']:.1f}° (z = {100 * ip['z_in_m']:.2f} cm), not at the CG plane z1 = "
                   f"{100 * ip['z_cg_m']:.2f} cm; the CG field is carried to it by plug transport (section ratio "
                   f"{ip['area_ratio']:.3g}, transit {ip['transit_s']:.3g} s = {ip['transit_periods']:.2f} T_S; "
                   f"docs/fem-flow.md, 'Inlet plane'). With the thesis' inlet at z1 the kinematic inlet compacts the "
                   f"long feed zone into a plug.")
    elif ip:
        out.append(f"The FEM inlet is the CG plane (z = {100 * ip['z_in_m']:.2f} cm, roll angle "
                   f"{ip['roll_angle_deg']:.1f}°), as in the thesis.")
    r = fem.get("fem_over_dem_inlet_mass_rate")
    if isinstance(r, (int, float)):
        phi = fem.get("dem_inlet_solid_fraction_flux_weighted", 0)
        fed = (f"at the DEM's flux-weighted solid fraction {phi:.2f} (fem.inlet_density_source: cg): the DEM's mass "
               f"rate" if abs(r - 1.0) < 1e-9 else
               f"at the thesis' inlet density ρ_in (its tapped density), not the DEM's solid fraction (flux-weighted "
               f"{phi:.2f} at z1): it takes in {r:.2f} of the DEM's mass rate")
        out.append(f"The FEM is fed the CG velocity {fed}; the mass-balance ribbon density of this feed is "
                   f"{fem.get('ribbon_density_estimate', float('nan')):.3f}.")
    fn = fem.get("feed_needs")
    if fn:
        out.append(f"For a ribbon density of {fn['ribbon_density_target']:.2f} this feed (at ρ_in = "
                   f"{fn['inlet_density']:.2f}) needs a gap of {1e3 * fn['gap_for_target_m']:.3g} mm at this roll "
                   f"speed, or {fn['roll_rpm_for_target']:.3g} rpm at this gap (mass balance; "
                   f"fem.inlet_density_source: cg feeds the DEM's solid fraction instead).")
    if ps.get("reached"):
        cpu = ps.get("cpu_time_march_s")
        out.append(f"Periodic state reached after {ps['periods_to_reach']:.0f} screw periods "
                   f"(t = {ps['t_reached_s']:.3g} s" + (f", {cpu:.0f} s of CPU" if isinstance(cpu, (int, float))
                                                        else "") + f"); criterion: {ps['criterion']}.")
    else:
        out.append(f"Periodic state NOT reached in {ps.get('periods_marched', 0):.1f} screw periods; criterion: "
                   f"{ps.get('criterion', '?')}.")
    qi = fem.get("mass_in_last_period")
    if isinstance(qi, (int, float)) and qi:
        out.append(f"Last period, of the inflow: stored {_pct(fem['mass_storage_rate_last_period'] / qi)}, "
                   f"clipped {_pct(fem['mass_clipped_rate_last_period'] / qi)}, moved by the density ceiling "
                   f"{_pct(fem.get('mass_moved_rate_last_period', 0.0) / qi)}; outflow/inflow − 1 = "
                   f"{_pct(fem['mass_out_last_period'] / qi - 1)}.")
    fz, s_in = fem.get("feed_zone"), fem.get("inlet_normal_stress_Pa")
    if fz and fz.get("rho_mean_last_period") is not None:
        ok = fz["rho_mean_last_period"] - fz["rho_in"] <= 0.05
        out.append(f"Feed zone (z = {100 * fz['z_from_m']:.2f}–{100 * fz['z_to_m']:.2f} cm): mean relative density "
                   f"{fz['rho_mean_last_period']:.3f}, largest {fz['rho_max_last_period']:.3f}, against ρ_in = "
                   f"{fz['rho_in']:.2f}: {'no plug' if ok else 'compacted (a plug)'}" + (
                       f"; mean inlet normal stress {s_in / 1e6:.3g} MPa" if isinstance(s_in, (int, float)) else "")
                   + ".")
    dm = fem.get("domain_mass") or {}
    if dm.get("fem"):
        j = (f", Johanson's estimate (nip angle {dm['johanson_nip_angle_deg']:.1f}°, slip region at "
             f"ρ_α = {dm['johanson_rho_alpha']:.2f}) {1e6 * dm['johanson']:.3g} cm³ (ratio "
             f"{dm['fem_over_johanson']:.2f})") if dm.get("johanson") else ""
        out.append(f"Powder in the domain: {1e6 * dm['fem']:.3g} cm³ of solid; the no-slip estimate "
                   f"{1e6 * dm['no_slip']:.3g} cm³ (ratio {dm['fem_over_no_slip']:.2f}){j}; the cold start "
                   f"{1e6 * dm['cold_start']:.3g} cm³.")
    dc = fem.get("die_curve") or {}
    if dc.get("peak_over_die"):
        out.append(f"Peak roll pressure {fem['peak_pressure_Pa'] / 1e6:.3g} MPa against the die-curve pressure "
                   f"{dc['die_pressure_at_rho_gap_Pa'] / 1e6:.3g} MPa at the ribbon density {dc['rho_gap']:.3f}: "
                   f"ratio {dc['peak_over_die']:.2f} (the peak is the largest over the width, the density the "
                   f"width's mean; shear in the nip lowers the pressure a density needs).")
    return [out[0], ""] + [" ".join(out[2:]), ""]


THESIS_STEADY_S = 3.0    # thesis 3.5.2: "at around t* = 3 s the roll compaction reaches a steady-state condition"


def _resolved_word(rec: dict | None, what: str = "amplitude") -> str:
    if not rec or rec.get(f"{what}_resolved") is None:
        return "not resolved (no noise band)"
    return "agrees" if rec[f"{what}_resolved"] else "not resolved"


def thesis_comparison_lines(metrics: dict) -> list[str]:
    """The report's paragraph comparing the run with the thesis' chapter-3.5.2 statements; each gets agrees / does
    not / not resolved with its numbers, all read from the FEM metrics (``side_to_side``, ``periodic_state``)."""
    fem = metrics.get("fem", {})
    side, ps = fem.get("side_to_side") or {}, fem.get("periodic_state") or {}
    if not side or not ps:
        return []
    T = side["period_s"]

    def amp(rec, sc, unit):
        hw = rec.get("amplitude_half_width")
        return (f"A₁ = {sc * rec['amplitude']:.3g}" + (f" ± {sc * hw:.2g}" if hw is not None else "")
                + (f" {unit}" if unit else ""))

    rows = []
    tr = [side.get(k) for k in ("density_A", "density_B", "pressure_A", "pressure_B")]
    words = [_resolved_word(r) for r in tr]
    w = "agrees" if "agrees" in words else words[0]
    rows.append(f"\"A sinusoidal pattern with the screw period\": {w} — first harmonic at T_S = {T:.3g} s of "
                f"ρ_A {amp(tr[0], 1, '')}, ρ_B {amp(tr[1], 1, '')}, p_A {amp(tr[2], 1e-6, 'MPa')}, "
                f"p_B {amp(tr[3], 1e-6, 'MPa')} (95 % DEM-noise intervals).")
    d, p = side["density"], side["pressure"]
    w1 = "agrees" if "agrees" in (_resolved_word(d), _resolved_word(d, "mean"), _resolved_word(p),
                                  _resolved_word(p, "mean")) else _resolved_word(d)
    hm = d.get("mean_half_width")
    rows.append(f"\"At a given time one side of the ribbon is denser than the other\": {w1} — ρ_A − ρ_B has mean "
                f"{d['mean_difference']:+.3g}" + (f" ± {hm:.2g}" if hm is not None else "") + f" and "
                f"{amp(d, 1, '')} at φ₁ = {d['phase_rad']:+.2f} rad; p_A − p_B {amp(p, 1e-6, 'MPa')}" + (
                    f"; the side-to-side difference lags the inlet's by {side['lag_inlet_to_gap_s']:.3g} s "
                    f"({side['lag_inlet_to_gap_periods']:.2f} T_S)" if "lag_inlet_to_gap_s" in side else "") + ".")
    if ps.get("reached"):
        settled = ps["t_reached_s"] - 2 * T          # the first of the two settled periods began here
        ok = abs(settled - THESIS_STEADY_S) <= T
        rows.append(f"\"Steady after about {THESIS_STEADY_S:g} s\": {'agrees' if ok else 'does not agree'} — the "
                    f"FEM's periods are settled from t = {settled:.3g} s (criterion met at {ps['t_reached_s']:.3g} s,"
                    f" after two settled periods).")
    else:
        rows.append(f"\"Steady after about {THESIS_STEADY_S:g} s\": does not agree — no periodic state within "
                    f"{ps.get('periods_marched', 0):.1f} screw periods.")
    return ["## Against the thesis (chapter 3.5.2)", "", *[f"- {r}" for r in rows], ""]


def _verdict(rec: dict) -> str:
    """'resolved (p = …)' or 'not resolved (p = …)' of a first-harmonic record of the CG metrics."""
    return f"{'resolved' if rec['resolved'] else 'not resolved'} (p = {rec['p_value']:.2g})"


def screw_signal_lines(metrics: dict) -> list[str]:
    """The report's section on the screw's period in the flow (CG ``screw_signal`` and ``inlet_harmonic``) and on
    the DEM sampling noise carried through the FEM (FEM ``noise_band``); every number read from the metrics."""
    cg, fem = metrics.get("cg", {}), metrics.get("fem", {})
    sig, inl = cg.get("screw_signal") or {}, cg.get("inlet_harmonic") or {}
    if "v_x" not in sig:
        return []
    zs = sig["planes_z"]
    alpha = sig["alpha"]
    out = ["## The screw's period in the flow", "",
           f"First harmonic at the screw frequency ω_S = {sig['omega_rad_s']:.4g} rad/s, fitted with "
           f"{sig['order']} harmonic(s) to every snapshot of the gathering window; 95 % intervals from a block "
           f"jackknife; 'resolved' where the test of no first harmonic gives p < α = {alpha:g}; 'changes' where the "
           f"per-period first harmonics disagree (p < 0.01).", "",
           "| quantity | " + " | ".join(f"z = {100 * z:.2f} cm" for z in zs) + " |",
           "|---|" + "---|" * len(zs)]
    rows = (("v_x", "plane-mean v_x", 100, "cm/s"), ("v_y", "plane-mean v_y", 100, "cm/s"),
            ("v_z", "plane-mean v_z", 100, "cm/s"), ("throughput", "volume throughput", 1e6, "cm³/s"))
    for key, label, f, unit in rows:
        if key not in sig:
            continue
        cells = [f"{f * r['amplitude']:.3g} ± {f * r['amplitude_ci95']:.2g} {unit}, {_verdict(r)}"
                 + ("" if r["stable"] else ", changes") for r in sig[key]]
        out.append(f"| {label}: amplitude A₁ | " + " | ".join(cells) + " |")
    lag, ci = sig.get("phase_lag_vx_minus_vy_rad"), sig.get("phase_lag_vx_minus_vy_ci95_rad")
    if lag:
        out.append("| φ(v_x) − φ(v_y) | " + " | ".join(f"{d:+.2f} ± {h:.2f} rad" for d, h in zip(lag, ci)) + " |")
        q = sig["quarter_period_lag_expected_rad"]
        judged = []
        for k, z in enumerate(zs):
            if not (sig["v_x"][k]["resolved"] and sig["v_y"][k]["resolved"]):
                judged.append(f"not resolved at z = {100 * z:.2f} cm")
            else:
                agree = sig["quarter_period_lag_consistent"][k]
                judged.append(f"{'agrees' if agree else 'does not agree'} at z = {100 * z:.2f} cm")
        out += ["", f"The thesis reads v_y leading v_x by a quarter period (φ(v_x) − φ(v_y) = {q:+.2f} rad for this "
                    f"screw's sense of rotation): " + "; ".join(judged) + "."]
    if inl:
        out += ["", f"At the inlet plane, node by node (false-discovery rate {inl['alpha']:g} over "
                    f"{inl['valid_nodes']} nodes with powder): the first harmonic of v_x is resolved at "
                    f"{100 * inl['v_x_resolved_fraction']:.0f} % of them, of v_y at "
                    f"{100 * inl['v_y_resolved_fraction']:.0f} %, of v_z at {100 * inl['v_z_resolved_fraction']:.0f} % "
                    f"(figure inlet_harmonic)."]
        cv = inl.get("cross_validation")
        if cv:
            out.append(f"Leave-one-period-out prediction error of the inlet momentum density against the number of "
                       f"harmonics K = {', '.join(map(str, cv['orders']))}: "
                       f"{', '.join(f'{e:.3f}' for e in cv['relative_error'])} (relative to the mean alone; this "
                       f"run uses K = {inl['order']}).")
    band = fem.get("noise_band")
    if band:
        out += ["", f"DEM sampling noise through the FEM ({band['replicates']} FEM reruns on delete-a-group jackknife "
                    f"replicates of the inlet fit, {band['cpu_time_s']:.0f} s of CPU): 95 % half-width of the "
                    f"last period's mean ρ_gap {band['mean_density_gap_half_width']:.3g}, of the peak pressure "
                    f"{band['peak_pressure_max_half_width_Pa'] / 1e6:.3g} MPa; the A and B traces carry their band "
                    f"in figure 3.15."]
    return out + [""]


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_fmt(x)}" for k, x in v.items())
    if isinstance(v, list) and len(v) <= 8 and all(isinstance(x, (int, float)) for x in v):
        return ", ".join(_fmt(float(x)) for x in v)
    if isinstance(v, (list, tuple)) and v and all(isinstance(x, dict) for x in v):
        return f"[{len(v)} records]"
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return f"[{len(v)} values]"
    return str(v)


def write_report(scene, root: Path, limitations: list[str] | None = None) -> Path:
    """Write report.md and report.html in ``root`` from the stages' metrics.json and figures/index.json."""
    root = Path(root)
    metrics = _load_metrics(root)

    (root / "figures").mkdir(parents=True, exist_ok=True)
    index = write_index(scene, root)
    lines = [f"# rollcomp report: {scene.name}", "",
             f"Scene `{scene.name}`, fidelity **{scene.fidelity}**. {scene.description.strip()}", ""]
    lines += ["## Key metrics", "", "| quantity | value | unit |", "|---|---|---|"]
    for stage, key, label, unit in KEY_METRICS:
        if key in metrics.get(stage, {}):
            lines.append(f"| {label} | {_fmt(metrics[stage][key])} | {unit} |")
    for stage in ("dem", "cg", "fem"):
        m = metrics.get(stage, {})
        wt = m.get("wall_time_s", m.get("wall_time_march_s"))
        if wt is not None:
            lines.append(f"| wall time, {stage} | {_fmt(wt)} | s |")
        if "wall_time_s" in m and "wall_time_march_s" in m:    # the part of it spent marching (after mesh, forms)
            lines.append(f"| wall time, {stage} time march | {_fmt(m['wall_time_march_s'])} | s |")
    lines += [""] + thesis_comparison_lines(metrics) + nip_state_lines(metrics) + screw_signal_lines(metrics)
    missing_stages = [s for s in ("dem", "cg", "fem") if s not in metrics]
    if missing_stages:
        lines += ["", f"Stages without results: {', '.join(missing_stages)}."]
    lines += ["", "## Figures", ""]
    for name, title in index.get("made", {}).items():
        lines += [f"### {name.replace('fig', 'Figure ').replace('_', '.')}: {title}", "",
                  f"![{name}](figures/{name}.png)", ""]
    if index.get("not_made"):
        lines += ["Figures not made:", ""]
        lines += [f"- {n}: {why}" for n, why in index["not_made"].items()]
        lines.append("")
    limitations = list(limitations or []) + caveats(scene, metrics)
    if limitations:
        lines += ["## What this scene cannot reproduce", ""] + [f"- {x}" for x in limitations] + [""]
    lines += ["## All metrics", ""]
    for stage, m in metrics.items():
        lines += [f"### {stage}", "", "| metric | value |", "|---|---|"]
        lines += [f"| {k} | {_fmt(v)} |" for k, v in m.items() if not isinstance(v, dict)]
        lines.append("")
    lines += ["## Provenance", "", f"- rollcomp {package_version()}, commit `{git_commit()}`",
              f"- report written {utc_now()}", "", "Scene file as run:", "", "```yaml",
              scene.source_text.rstrip() or "(not recorded)", "```", ""]
    md = "\n".join(lines)
    write_text(root / "report.md", md)
    write_text(root / "report.html", _to_html(md, scene.name))
    return root / "report.md"


def _to_html(md: str, title: str) -> str:
    """The report's Markdown as standalone HTML (markdown-it-py, CommonMark with tables; raw HTML is escaped)."""
    from markdown_it import MarkdownIt

    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(md)
    return ("<!doctype html><html><head><meta charset='utf-8'><title>rollcomp: " + html.escape(title) +
            "</title><style>body{font-family:sans-serif;max-width:60em;margin:auto}td,th{border:1px solid #ccc;"
            "padding:2px 6px}table{border-collapse:collapse}img{max-width:100%}</style></head><body>\n" + body +
            "</body></html>\n")
