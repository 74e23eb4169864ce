"""The rollcomp CLI: help on every subcommand, exit codes, stage availability reporting."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import cli

ROOT = Path(__file__).resolve().parents[2]
TINY = str(ROOT / "scenes" / "tiny.yaml")


@pytest.mark.parametrize("cmd", ["check", "dem", "cg", "fem", "conveyor", "figures", "report", "gallery", "run", "verify", "study", "effects", "schema"])
def test_help_of_every_subcommand(cmd, capsys):
    assert cli.main([cmd, "--help"]) == 0
    assert "usage: rollcomp" in capsys.readouterr().out


def test_no_command_is_a_usage_error(capsys):
    assert cli.main([]) == 2


def test_missing_scene_file_exits_2(capsys, tmp_path):
    assert cli.main(["check", str(tmp_path / "nope.yaml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_stage_not_built_exits_2(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(cli.STAGES, "fem", ("fem.no_such_module", "test"))
    assert cli.main(["--results", str(tmp_path), "fem", TINY]) == 2
    assert "not built yet" in capsys.readouterr().err


def test_conveyor_refuses_a_scene_of_another_device(capsys, tmp_path):
    """`rollcomp conveyor` runs conveyor scenes only: a B050H scene is bad input (exit 2), named in the message."""
    assert cli.main(["--results", str(tmp_path), "conveyor", TINY]) == 2
    assert "device.kind" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_verify_unknown_stage_is_usage_error(capsys):
    assert cli.main(["verify", "nothing"]) == 2


def test_verify_json_format(monkeypatch, capsys, tmp_path):
    """The JSON report has the documented shape; exit 1 when a case fails."""
    mod = tmp_path / "fake_verify_mod.py"
    mod.write_text(
        "from pipeline.verification import Case, Catalogue\n"
        "CATALOGUE = Catalogue(__name__, [Case('a', 'q', 0.01, 'r'), Case('b', 'q', 0.01, 'r')])\n"
        "def run_cases(quick=False):\n"
        "    return [dict(name='a', quantity='q', unit='s', expected=1.0, measured=1.0, rel_error=0.0,\n"
        "                 tolerance=0.01, passed=True, parameters={}),\n"
        "            dict(name='b', quantity='q', unit='s', expected=1.0, measured=2.0, rel_error=1.0,\n"
        "                 tolerance=0.01, passed=False, parameters={})]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(cli.VERIFY, "cg", ("fake_verify_mod",))
    assert cli.main(["verify", "cg", "--json"]) == 1
    rep = json.loads(capsys.readouterr().out)
    assert rep["format"] == "rollcomp.verify" and rep["version"] == 1 and rep["stage"] == "cg"
    assert [c["passed"] for c in rep["cases"]] == [True, False] and rep["passed"] is False


def test_verify_missing_module_fails(monkeypatch, capsys, tmp_path):
    """A verification module listed in VERIFY that cannot be found is a failure (exit 1), not a silent pass."""
    mod = tmp_path / "fake_verify_ok.py"
    mod.write_text("from pipeline.verification import Case, Catalogue\n"
                   "CATALOGUE = Catalogue(__name__, [Case('a', 'q', 0.01, 'r')])\n"
                   "def run_cases(quick=False):\n"
                   "    return [dict(name='a', quantity='q', unit='s', expected=1.0, measured=1.0, rel_error=0.0,\n"
                   "                 tolerance=0.01, passed=True, parameters={})]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(cli.VERIFY, "cg", ("fake_verify_ok", "no_such_verify_module"))
    assert cli.main(["verify", "cg", "--json"]) == 1
    rep = json.loads(capsys.readouterr().out)
    assert rep["passed"] is False and rep["missing_modules"] == ["no_such_verify_module"]
    monkeypatch.setitem(cli.VERIFY, "cg", ("no_such_verify_module",))
    assert cli.main(["verify", "cg"]) == 1
    assert "no_such_verify_module" in capsys.readouterr().out
    for stage in ("dem", "fem"):   # `verify all`: the other stages pass, the missing module alone fails the run
        monkeypatch.setitem(cli.VERIFY, stage, ("fake_verify_ok",))
    assert cli.main(["verify", "all"]) == 1
    assert "no_such_verify_module" in capsys.readouterr().out


def test_console_script_installed():
    exe = Path(sys.executable).with_name("rollcomp")
    r = subprocess.run([str(exe), "check", TINY], capture_output=True, text=True)
    assert r.returncode == 0 and "name: tiny" in r.stdout
