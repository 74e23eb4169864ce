"""Scene validation: shipped scenes are valid, wrong scenes exit 2 with a message naming the key."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.cli import main
from pipeline.scene import SceneError, load_scene, parse_scene, resolved_yaml, scene_markdown

ROOT = Path(__file__).resolve().parents[2]
BAD = sorted((ROOT / "tests" / "data" / "bad_scenes").glob("*.yaml"))


def expected_key(path: Path) -> str:
    m = re.match(r"#\s*expect:\s*(.+?)\s*$", path.read_text().splitlines()[0])
    assert m, f"{path.name} must start with '# expect: <key path>'"
    return m.group(1)


@pytest.mark.parametrize("name", ["b050h_paper", "b050h_quick", "b050h_standard", "tiny"])
def test_shipped_scenes_are_valid(name, capsys):
    assert main(["check", str(ROOT / "scenes" / f"{name}.yaml")]) == 0
    out = capsys.readouterr().out
    assert f"name: {name}" in out and "youngs_modulus" in out  # resolved scene, defaults filled in


def test_at_least_eight_bad_scenes():
    assert len(BAD) >= 8


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scene_exits_2_naming_the_key(path, capsys):
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    key = expected_key(path)
    assert f"- {key}:" in err, err
    assert "got" in err


def test_error_names_value_and_allowed():
    with pytest.raises(SceneError) as exc:
        parse_scene({"name": "x", "particles": {"radius": -1.0}})
    msg = str(exc.value)
    assert "particles.radius" in msg and "-1.0" in msg and "> 0" in msg and "unit: m" in msg


def test_several_problems_are_all_reported():
    with pytest.raises(SceneError) as exc:
        parse_scene({"name": "x", "foo": 1, "particles": {"poisson": 0.7}})
    assert [k for k, _, _ in exc.value.problems] == ["particles.poisson", "contacts", "foo"]


def test_paper_scene_matches_thesis_tables():
    s = load_scene(ROOT / "scenes" / "b050h_paper.yaml")
    assert s.device.screw.period == pytest.approx(1.25)                      # T_S at 48 rpm
    assert s.device.rolls.diameter * s.device.rolls.omega / 2 == pytest.approx(0.0314, rel=1e-2)  # 3.14 cm/s
    assert s.cg.grid.dx == pytest.approx(0.00125) and s.cg.grid.dy == pytest.approx(0.05 / 26)
    assert s.cg_width == pytest.approx(0.00225)
    assert s.device.planes.as_list() == pytest.approx([0.12, 0.15, 0.165, 0.1875, 0.21])


def test_resolved_yaml_round_trips():
    s = load_scene(ROOT / "scenes" / "tiny.yaml")
    import yaml
    again = parse_scene(yaml.safe_load(resolved_yaml(s)))
    assert again.model_dump() == s.model_dump()


def test_schema_reference_lists_every_leaf_with_unit():
    md = scene_markdown()
    assert "`particles.youngs_modulus` | Pa" in md and "`cg.grid.nx`" in md


def test_docs_scene_reference_is_current():
    """docs/scenes.md embeds `rollcomp schema`; regenerate with `rollcomp schema` if this fails."""
    doc = (ROOT / "docs" / "scenes.md").read_text()
    assert scene_markdown() in doc


def test_console_script_and_module(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pipeline.cli", "check", str(BAD[0])], capture_output=True,
                       text=True)
    assert r.returncode == 2 and expected_key(BAD[0]) in r.stderr


def test_docs_effects_table_is_current():
    from pipeline.effects import effects_markdown
    assert effects_markdown() in (ROOT / "docs" / "effects.md").read_text()


def test_effects_registry_matches_schema():
    """Every registry entry is a scene key with the same allowed values and default, and vice versa."""
    from typing import get_args
    from pipeline.effects import EFFECTS
    from pipeline.scene import DemEffects, FemEffects
    models = {"dem": DemEffects, "fem": FemEffects}
    for e in EFFECTS:
        fi = models[e.stage].model_fields[e.name]
        allowed = get_args(fi.annotation) or (False, True)
        assert set(allowed) == set(e.choices), e.name
        assert fi.default == e.default, e.name
    assert sum(len(m.model_fields) for m in models.values()) == len(EFFECTS)
