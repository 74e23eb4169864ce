"""report.html is the report's Markdown rendered by a Markdown library: inline code and emphasis become tags,
list items sit in a list, tables are tables; the FEM wall time is the stage's, with the march's beside it."""
import json
from pathlib import Path

from pipeline.report import write_report
from pipeline.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]


def test_report_html_is_rendered_markdown(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    (tmp_path / "fem").mkdir()
    (tmp_path / "fem" / "metrics.json").write_text(json.dumps({"wall_time_s": 65.0, "wall_time_march_s": 42.0,
                                                               "peak_pressure_Pa": 2.5e7}))
    write_report(scene, tmp_path, limitations=["a <b>raw</b> tag is text"])
    md = (tmp_path / "report.md").read_text()
    assert "| wall time, fem | 65 | s |" in md and "| wall time, fem time march | 42 | s |" in md
    page = (tmp_path / "report.html").read_text()
    assert "Scene <code>tiny</code>, fidelity <strong>test</strong>" in page
    assert "**" not in page and "`" not in page.split("<pre>")[0]
    assert page.count("<ul>") >= 1 and page.count("<li>") >= 1
    first_li = page.index("<li>")
    assert page.rfind("<ul>", 0, first_li) > page.rfind("</ul>", 0, first_li)      # every item inside a list
    assert "<table>" in page and "<th>quantity</th>" in page
    assert "&lt;b&gt;raw&lt;/b&gt;" in page and "<b>raw</b>" not in page
