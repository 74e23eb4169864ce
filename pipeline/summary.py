"""The end-of-run summary on the terminal: per stage its wall time and key numbers, then where the report is.

Read from the stages' ``metrics.json`` (the same numbers the report shows), so it says nothing the files do not.
"""
from __future__ import annotations

import json
from pathlib import Path

__all__ = ["run_summary", "SUMMARY_KEYS"]

#: stage -> (metric key, label, unit, format) shown when present
SUMMARY_KEYS = {
    "dem": (("steady_reached", "steady state", "", "{}"),
            ("particles_final", "particles", "", "{:d}"),
            ("continuity_rel_spread_z0_z3", "throughput spread z0..z3", "", "{:.1%}")),
    "cg": (("flux_ratio", "flux ratio", "", "{:.3f}"),),
    "fem": (("peak_pressure_Pa", "peak pressure", "MPa", "{:.3g}"),
            ("ribbon_density_mean", "ribbon density", "", "{:.3f}"),
            ("mass_balance_rel_error", "mass balance", "", "{:.1%}")),
}
_SCALE = {"peak_pressure_Pa": 1e-6}


def _metrics(root: Path, stage: str) -> dict | None:
    p = root / stage / "metrics.json"
    try:
        return json.loads(p.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def _value(key, fmt, v) -> str | None:
    if v is None or isinstance(v, (list, dict)):
        return None
    try:
        return fmt.format(v * _SCALE.get(key, 1) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
    except (ValueError, TypeError):
        return str(v)


def run_summary(scene_name: str, root, report=None, figures_made: int | None = None,
                not_built=()) -> str:
    """Lines for the terminal after ``rollcomp run``: one per stage with metrics, then the outputs and report."""
    root = Path(root)
    lines = [f"rollcomp run {scene_name}: done"]
    for stage, keys in SUMMARY_KEYS.items():
        m = _metrics(root, stage)
        if m is None:
            continue
        parts = []
        wt = m.get("wall_time_s")
        if isinstance(wt, (int, float)):
            parts.append(f"{wt:.0f} s")
        if m.get("status") not in (None, "ok"):
            parts.append(f"status {m['status']}")
        for key, label, unit, fmt in keys:
            s = _value(key, fmt, m.get(key))
            if s is not None:
                parts.append(f"{label} {s}" + (f" {unit}" if unit else ""))
        lines.append(f"  {stage:<4} " + ", ".join(parts))
    if figures_made is not None:
        lines.append(f"  figures: {figures_made} in {root / 'figures'}")
    if not_built:
        lines.append("  not built yet: " + ", ".join(not_built))
    lines.append(f"  outputs: {root}/")
    if report is not None:
        report = Path(report)
        lines.append(f"  report:  {report} (and {report.with_suffix('.html')})")
    return "\n".join(lines)
