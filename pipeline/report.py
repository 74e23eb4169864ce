"""``results/<scene>/report.md`` (and ``report.html``): figures, key metrics and provenance of one scene's run."""
from __future__ import annotations

import html
import json
import os
from pathlib import Path

from .provenance import git_commit, package_version, utc_now

__all__ = ["write_report", "KEY_METRICS"]

#: (stage, metric key, label, unit) shown first when present; every other metric follows in its stage's table
KEY_METRICS = (
    ("dem", "steady_state_time", "steady-state time", "s"),
    ("dem", "steady_state_reached", "steady state reached", ""),
    ("dem", "mean_throughput", "mean volume throughput (z0-z3)", "m^3/s"),
    ("dem", "n_particles", "particles in the device", ""),
    ("cg", "inlet_vz_min", "inlet v_z min", "m/s"),
    ("cg", "inlet_vz_max", "inlet v_z max", "m/s"),
    ("cg", "inlet_vz_mean", "inlet v_z mean", "m/s"),
    ("fem", "peak_pressure", "peak roll pressure", "Pa"),
    ("fem", "ribbon_density_mean", "ribbon relative density, mean", ""),
    ("fem", "density_amplitude_A", "ribbon density amplitude at A", ""),
    ("fem", "density_amplitude_B", "ribbon density amplitude at B", ""),
    ("fem", "period_A", "oscillation period at A", "s"),
    ("fem", "phase_lag", "inlet-to-gap phase lag", "s"),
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


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return f"[{len(v)} values]"
    return str(v)


def write_report(scene, root: Path, limitations: list[str] | None = None) -> Path:
    """Write report.md and report.html in ``root`` from the stages' metrics.json and figures/index.json."""
    root = Path(root)
    metrics = _load_metrics(root)
    idx_path = root / "figures" / "index.json"
    index = json.loads(idx_path.read_text()) if idx_path.exists() else {"made": {}, "not_made": {}}
    lines = [f"# rollcomp report: {scene.name}", "",
             f"Scene `{scene.name}`, fidelity **{scene.fidelity}**. {scene.description.strip()}", ""]
    lines += ["## Key metrics", "", "| quantity | value | unit |", "|---|---|---|"]
    for stage, key, label, unit in KEY_METRICS:
        if key in metrics.get(stage, {}):
            lines.append(f"| {label} | {_fmt(metrics[stage][key])} | {unit} |")
    for stage in ("dem", "cg", "fem"):
        if "wall_time_s" in metrics.get(stage, {}):
            lines.append(f"| wall time, {stage} | {_fmt(metrics[stage]['wall_time_s'])} | s |")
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
    _atomic_write(root / "report.md", md)
    _atomic_write(root / "report.html", _to_html(md, scene.name))
    return root / "report.md"


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _to_html(md: str, title: str) -> str:
    """A small Markdown subset (headings, tables, images, lists, code blocks) to standalone HTML."""
    out, in_code, in_table = [], False, False
    for line in md.splitlines():
        if line.startswith("```"):
            out.append("</pre>" if in_code else "<pre>")
            in_code = not in_code
            continue
        if in_code:
            out.append(html.escape(line))
            continue
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<td>{html.escape(c).replace('`', '')}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{html.escape(line[level:].strip())}</h{level}>")
        elif line.startswith("!["):
            alt, src = line[2:].split("](")
            out.append(f'<p><img src="{html.escape(src.rstrip(")"))}" alt="{html.escape(alt)}" width="720"></p>')
        elif line.startswith("- "):
            out.append(f"<li>{html.escape(line[2:])}</li>")
        elif line.strip():
            out.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        out.append("</table>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>rollcomp: " + html.escape(title) +
            "</title><style>body{font-family:sans-serif;max-width:60em;margin:auto}td{border:1px solid #ccc;"
            "padding:2px 6px}table{border-collapse:collapse}</style></head><body>\n" + "\n".join(out) +
            "\n</body></html>\n")
