"""`rollcomp check` runs every refusal a stage makes before its work (dem/fem ``preflight``, the CG settings), the
stages run the same function first, and the YAML loader refuses what it used to accept silently. No stage runs here:
every scene below is refused before any work, or only checked."""
import copy
import json
import sys
from pathlib import Path

import pytest
import yaml

from pipeline import cli
from pipeline.scene import SceneError, load_scene, parse_scene
from pipeline.stages import run_stage

ROOT = Path(__file__).resolve().parents[2]
BAD = ROOT / "tests" / "data" / "bad_scenes"
PAPER = ROOT / "scenes" / "b050h_paper.yaml"


def _scene(**changes):
    """The paper scene with ``changes`` ({"fem.density_ceiling": 0.6, ...}) applied, validated."""
    data = load_scene(PAPER).model_dump(mode="json")
    for key, value in changes.items():
        node = data
        *path, last = key.split(".")
        for k in path:
            node = node[k]
        node[last] = value
    return parse_scene(data)


def _write(tmp_path, scene, name="s.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(scene.model_dump(mode="json"), sort_keys=False))
    return str(path)


# (changes, key named, stage whose preflight refuses it)
STAGE_REFUSALS = [
    ({"dem.dt": 1e-5}, "dem.dt", "dem"),
    ({"device.rolls.gap_dem": 0.07}, "device.rolls.gap_dem", "dem"),
    ({"device.hopper.width": 0.039}, "device.hopper.width", "dem"),
    ({"dem.max_overlap": 1.0}, "dem.max_overlap", "dem"),
    ({"effects.dem.cohesion": "elastoplastic", "contacts.cohesion.phi": 3.0, "dem.dt": 1e-7},
     "contacts.cohesion.phi", "dem"),
    ({"fem.inlet_density": 0.8, "fem.density_ceiling": 0.6}, "fem.density_ceiling", "fem"),
    ({"fem.inlet_density": 0.97}, "fem.inlet_density", "fem"),
    ({"fem.roll_friction": 1.8}, "fem.roll_friction", "fem"),
    ({"device.rolls.omega_rpm": 0.0}, "device.rolls.omega_rpm", "fem"),
    ({"fem.steps_per_period": 1, "device.screw.omega_rpm": 1.0}, "fem.steps_per_period", "fem"),
    ({"effects.fem.inlet": "uniform", "fem.uniform_inlet_velocity": 0.05}, "fem.uniform_inlet_velocity", "fem"),
    ({"effects.fem.inlet": "uniform", "fem.ribbon_density_target": 0.95, "fem.density_ceiling": 0.9},
     "fem.ribbon_density_target", "fem"),
]


def _preflight(stage):
    if stage == "dem":
        from dem.stage import preflight
        return preflight
    from fem.stage import preflight
    return preflight


@pytest.mark.parametrize("changes,key,stage", STAGE_REFUSALS, ids=[k for _, k, _ in STAGE_REFUSALS])
def test_every_stage_refusal_fails_check_with_the_scene_key(changes, key, stage, tmp_path, capsys):
    scene = _scene(**changes)
    with pytest.raises(ValueError) as exc:          # the stage refuses it ...
        _preflight(stage)(scene)
    msg = str(exc.value)
    assert msg.startswith(f"{key}: got "), msg
    assert "FlowSettings" not in msg and "FEMSettings" not in msg and "rho_" not in msg
    assert cli.main(["check", _write(tmp_path, scene)]) == 2   # ... and so does check, with the same message
    err = capsys.readouterr().err
    assert f"  - {msg.split('; ')[0]}" in err and "a stage would refuse" in err


def test_the_paper_scene_passes_every_preflight():
    assert cli.preflight_problems(_scene()) == []


@pytest.mark.parametrize("name", ["b050h_quick_cohesive", "conveyor_ch2"])
def test_other_shipped_scenes_pass_check(name, capsys):
    assert cli.main(["check", str(ROOT / "scenes" / f"{name}.yaml")]) == 0


def test_a_scene_with_only_the_required_keys_passes_every_stage(tmp_path, capsys):
    """The schema's defaults build a press the DEM accepts (the default hopper is narrower than the casing)."""
    text = (BAD / "missing_contacts.yaml").read_text().replace("bad_no_contacts", "minimal") + (
        "contacts:\n  particle_particle: {restitution: 0.8, friction: 0.5, rolling_friction: 0.2}\n"
        "  particle_wall: {restitution: 0.8, friction: 0.2, rolling_friction: 0.1}\n")
    (tmp_path / "m.yaml").write_text(text)
    assert cli.main(["check", str(tmp_path / "m.yaml")]) == 0, capsys.readouterr().err


def test_stages_run_their_preflight_before_any_work(tmp_path):
    from dem.stage import StageError
    from dem.stage import run as dem_run
    from fem.scene_settings import FEMInputError
    from fem.stage import run as fem_run
    with pytest.raises(StageError, match=r"^dem\.dt: got"):
        dem_run(_scene(**{"dem.dt": 1e-5}), tmp_path / "dem")
    with pytest.raises(FEMInputError, match=r"^fem\.density_ceiling: got"):
        fem_run(_scene(**{"fem.inlet_density": 0.8, "fem.density_ceiling": 0.6}), tmp_path / "fem", inlet=None)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("cmd", ["dem", "cg", "run"])
def test_a_stage_command_refuses_a_scene_a_later_stage_refuses(cmd, tmp_path, capsys):
    """The FEM ceiling below the inlet density stops `rollcomp dem` before the DEM runs."""
    path = _write(tmp_path, _scene(**{"fem.inlet_density": 0.8, "fem.density_ceiling": 0.6}))
    assert cli.main(["--results", str(tmp_path / "results"), cmd, path]) == 2
    assert "- fem.density_ceiling: got 0.6" in capsys.readouterr().err
    assert not (tmp_path / "results").exists()


def test_fem_messages_name_scene_keys():
    from fem.scene_settings import _scene_message
    assert _scene_message("FlowSettings.density_ceiling = 0.6 must exceed inlet_density = 0.8") == \
        "fem.density_ceiling: got 0.6; must exceed fem.inlet_density = 0.8"
    assert _scene_message("NipGeometry.gap = 0.07 must be smaller than w_chamber = 0.06") == \
        "device.rolls.gap_fem: got 0.07; must be smaller than device.chamber.width = 0.06"


# ------------------------------------------------------------------------------------------------ YAML and schema
def _problems(text, tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(SceneError) as exc:
        load_scene(p)
    return exc.value.problems, str(exc.value)


CONTACTS = ("contacts:\n  particle_particle: {restitution: 0.8, friction: 0.5, rolling_friction: 0.2}\n"
            "  particle_wall: {restitution: 0.8, friction: 0.2, rolling_friction: 0.1}\n")


def test_duplicate_keys_are_refused_with_their_path_and_lines(tmp_path):
    problems, msg = _problems("name: x\nseed: 1\nseed: 7\n" + CONTACTS
                              + "dem:\n  dt: 1.0e-6\n  dt: 2.0e-6\n", tmp_path)
    keys = {k: (v, a) for k, v, a in problems}
    assert set(keys) == {"seed", "dem.dt"}
    assert keys["seed"][0] == ["1", "7"] and "lines 2, 3" in keys["seed"][1]
    assert "duplicate key" in msg


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("name: x\n" + CONTACTS + "_law: &law {restitution: 0.8, friction: 0.5, rolling_friction: 0.2}\n")
    problems = _problems(p.read_text(), tmp_path)[0]
    assert [k for k, _, _ in problems] == ["_law"]          # an unknown key, not a duplicate
    text = ("name: x\ncontacts:\n  particle_particle: &pp {restitution: 0.8, friction: 0.5, rolling_friction: 0.2}\n"
            "  particle_wall:\n    <<: *pp\n    friction: 0.2\n")
    p.write_text(text)
    assert load_scene(p).contacts.particle_wall.friction == 0.2


def test_sections_without_defaults_are_required():
    data = load_scene(PAPER).model_dump(mode="json")
    for missing in ("contacts", "contacts.particle_wall"):
        d = copy.deepcopy(data)
        if "." in missing:
            del d["contacts"]["particle_wall"]
        else:
            del d["contacts"]
        with pytest.raises(SceneError) as exc:
            parse_scene(d)
        assert [(k, a) for k, _, a in exc.value.problems] == [(missing, "required key is missing")]


@pytest.mark.parametrize("value,words", [(".nan", "finite number"), (".inf", "finite number"),
                                         ("-.inf", "finite number"), ("true", "a boolean"), ("false", "a boolean")])
def test_non_finite_numbers_and_booleans_say_so(value, words, tmp_path):
    problems, msg = _problems(f"name: x\n{CONTACTS}dem: {{dt: {value}}}\n", tmp_path)
    assert len(problems) == 1 and problems[0][0] == "dem.dt", msg
    assert words in problems[0][2] and "<=" not in problems[0][2]


def test_booleans_stay_booleans_where_the_schema_wants_one():
    assert _scene(**{"dem.dt_override": True}).dem.dt_override is True
    with pytest.raises(SceneError, match="a boolean"):
        _scene(**{"fem.velocity_degree": True})               # Literal[1, 2]: True would read as 1


@pytest.mark.parametrize("key,suggestion", [("dem.dtt", "did you mean dem.dt?"),
                                            ("device.screw.pich", "did you mean device.screw.pitch?"),
                                            ("dt", "did you mean dem.dt?")])
def test_unknown_keys_suggest_the_nearest(key, suggestion):
    data = load_scene(PAPER).model_dump(mode="json")
    node = data
    *path, last = key.split(".")
    for k in path:
        node = node[k]
    node[last] = 1
    with pytest.raises(SceneError) as exc:
        parse_scene(data)
    (k, _, allowed), = exc.value.problems
    assert k == key and allowed.endswith(suggestion)


def test_a_device_without_kind_is_the_default_press():
    data = {"name": "x", **yaml.safe_load(CONTACTS), "device": {"rolls": {"gap_dem": 0.003}}}
    assert parse_scene(data).device.kind == "b050h"


# ------------------------------------------------------------------------------------------------ metrics.json
def _fake_stage(monkeypatch, tmp_path, body):
    """A stage module ``fake_cg_stage`` (a file in tmp_path) in place of the CG stage; returns the imported module."""
    import importlib
    (tmp_path / "fake_cg_stage.py").write_text(body)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "fake_cg_stage", raising=False)
    monkeypatch.setitem(cli.STAGES, "cg", ("fake_cg_stage", "fake"))
    return importlib.import_module("fake_cg_stage")


def test_metrics_json_is_rewritten_on_every_run(monkeypatch, tmp_path):
    """A stage that leaves metrics.json to the CLI: a rerun replaces the file (it used to keep the first run's)."""
    mod = _fake_stage(monkeypatch, tmp_path, "N = [39]\ndef run(scene, out, **kw):\n    return {'n_x': N[0]}\n")
    scene = _scene()
    run_stage("cg", scene, tmp_path / "r")
    mod.N[0] = 41
    run_stage("cg", scene, tmp_path / "r")
    m = json.loads((tmp_path / "r" / "cg" / "metrics.json").read_text())
    assert m["n_x"] == 41 and "wall_time_s" in m
    assert not [p for p in (tmp_path / "r" / "cg").iterdir() if p.name != "metrics.json"]   # no temporary left


def test_a_stage_s_own_metrics_json_is_kept_and_a_stale_one_dropped(monkeypatch, tmp_path):
    body = ("import json\nWRITE = [True]\n"
            "def run(scene, out, **kw):\n"
            "    if WRITE[0]:\n"
            "        (out / 'metrics.json').write_text(json.dumps({'rich': [1, 2], 'n_x': 1}))\n"
            "    return {'n_x': 2, '_series': object()}\n")
    mod = _fake_stage(monkeypatch, tmp_path, body)
    scene = _scene()
    run_stage("cg", scene, tmp_path / "r")
    m = json.loads((tmp_path / "r" / "cg" / "metrics.json").read_text())
    assert m["rich"] == [1, 2] and m["n_x"] == 2 and "_series" not in m
    mod.WRITE[0] = False                              # this run writes nothing: the earlier file is not merged in
    run_stage("cg", scene, tmp_path / "r")
    assert "rich" not in json.loads((tmp_path / "r" / "cg" / "metrics.json").read_text())


def test_check_reports_a_cg_settings_refusal(monkeypatch, tmp_path, capsys):
    """The CG stage's own settings check is part of check (coarse_grain.settings.settings_from_scene().validate())."""
    import coarse_grain.settings as cg

    def refuse(scene):
        raise cg.SettingsError("cg setting width=0.0 must be a finite positive number")
    monkeypatch.setattr(cg, "settings_from_scene", refuse)
    assert cli.main(["check", _write(tmp_path, _scene())]) == 2
    assert "  - cg: got settings the CG stage refuses; cg setting width=0.0" in capsys.readouterr().err
