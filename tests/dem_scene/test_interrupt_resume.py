"""`rollcomp dem` stopped by SIGINT/SIGTERM (filling, transient, gathering) or by its overlap guard: the exit code, one
line and no traceback, no complete-looking contract on disk, `rollcomp cg` refusing what is left (exit 2, naming the
file), and a rerun that resumes from the last checkpoint and, on one thread, writes the uninterrupted run's datasets
bit for bit. A short tiny scene (0.4 s simulated, a checkpoint every 0.02 s): about 40 s in all."""
import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from tests.conftest import ROOT

ROLLCOMP = [sys.executable, "-m", "pipeline.cli"]
ENV = dict(os.environ, NUMBA_NUM_THREADS="1")
CONTRACTS = ("particles.h5", "throughput.h5")


def _scene(tmp: Path, name: str, fem_inlet: str = "cg", **dem) -> Path:
    d = yaml.safe_load((ROOT / "scenes" / "tiny.yaml").read_text())
    d["name"] = name
    d.setdefault("effects", {}).setdefault("fem", {})["inlet"] = fem_inlet
    d["dem"]["loading"]["max_time"] = 0.04
    d["dem"]["steady"]["max_transient_time"] = 0.04
    d["dem"].update(full_snapshot_interval=0.02, checkpoint_interval=0.02, gathering_periods=1, **dem)
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def _rollcomp(results, *args, signal_at=None, sig=signal.SIGINT, signal_on_file=None):
    """Run `rollcomp --results RESULTS ARGS`; send ``sig`` at the first stderr line containing ``signal_at`` (or
    once the file ``signal_on_file`` exists). Returns (exit code, stderr lines without the progress lines)."""
    p = subprocess.Popen([*ROLLCOMP, "--results", str(results), *map(str, args)], cwd=ROOT, env=ENV,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    watchdog = threading.Timer(240, p.kill)
    watchdog.start()
    lines, sent = [], []

    def watch_file():
        while p.poll() is None and not sent:
            if signal_on_file.exists():
                p.send_signal(sig)
                sent.append(True)
            threading.Event().wait(0.05)

    if signal_on_file is not None:
        threading.Thread(target=watch_file, daemon=True).start()
    try:
        for line in p.stderr:
            lines.append(line.rstrip("\n"))
            if signal_at is not None and not sent and signal_at in line:
                p.send_signal(sig)
                sent.append(True)
        rc = p.wait()
    finally:
        watchdog.cancel()
    assert (signal_at is None and signal_on_file is None) or sent, "no signal sent:\n" + "\n".join(lines)
    return rc, [ln for ln in lines if ", elapsed " not in ln]   # less the progress lines


def _datasets(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def _assert_nothing_complete(out: Path):
    for name in CONTRACTS:
        assert not (out / name).exists(), f"{name} under its final name after a stop"
    for f in out.iterdir():
        if f.is_file() and ".h5" in f.name:
            with h5py.File(f, "r") as h5:
                assert not h5.attrs.get("complete", False), f"{f.name} looks complete"


def _assert_stopped(rc, lines, code, what):
    assert rc == code, "\n".join(lines)
    assert not any("Traceback" in ln or "Error" in ln.split(":")[0] for ln in lines), "\n".join(lines)
    assert lines[-1].startswith(f"rollcomp dem: {what}"), "\n".join(lines)


def _assert_cg_refuses(results, scene):
    rc, lines = _rollcomp(results, "cg", scene)
    assert rc == 2, "\n".join(lines)
    assert any("particles.h5" in ln or "throughput.h5" in ln for ln in lines), "\n".join(lines)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dem_reference")
    scene = _scene(tmp, "tinystop")
    rc, lines = _rollcomp(tmp / "results", "dem", scene)
    assert rc == 0, "\n".join(lines)
    out = tmp / "results" / "tinystop" / "dem"
    assert not (out / "checkpoint.npz").exists()           # a finished run leaves no checkpoint
    return {name: _datasets(out / name) for name in CONTRACTS}


def test_interrupted_dem_resumes_and_repeats_the_uninterrupted_run(tmp_path, reference):
    scene = _scene(tmp_path, "tinystop")
    results = tmp_path / "results"
    out = results / "tinystop" / "dem"
    last = None
    for sig, where, phase in ((signal.SIGINT, "0.0200 s: checkpoint (fill)", "fill"),
                              (signal.SIGTERM, "0.0600 s: checkpoint (transient)", "transient"),
                              (signal.SIGINT, "0.1400 s: checkpoint (gathering)", "gathering")):
        rc, lines = _rollcomp(results, "dem", scene, signal_at=where, sig=sig)
        _assert_stopped(rc, lines, 128 + sig, f"interrupted by {sig.name} at t = ")
        assert f"({phase})" in lines[-1] and "resumes from the checkpoint at t = " in lines[-1]
        if last is not None:
            assert any(f"t = {last} s: resumed" in ln for ln in lines), "\n".join(lines)
        last = where.split(" s:")[0]
        _assert_nothing_complete(out)
        m = json.loads((out / "metrics.json").read_text())
        assert m["status"] == "interrupted" and sig.name in m["error"]
        assert m["checkpoint_t"] == pytest.approx(float(last))
        if phase == "fill":
            _assert_cg_refuses(results, scene)
    rc, lines = _rollcomp(results, "dem", scene)
    assert rc == 0 and any(f"t = {last} s: resumed" in ln for ln in lines), "\n".join(lines)
    for name in CONTRACTS:
        got = _datasets(out / name)
        assert got.keys() == reference[name].keys()
        for key, want in reference[name].items():
            if key != "extra/wall_time":   # wall-clock seconds, the one series that is not simulated
                assert got[key].dtype == want.dtype and np.array_equal(got[key], want), f"{name}:{key} differs"


def test_failed_dem_writes_no_contract_and_resumes_into_the_same_failure(tmp_path):
    scene = _scene(tmp_path, "tinyfail", max_overlap=0.1)   # trips the overlap guard at t = 0.047 s (transient)
    results = tmp_path / "results"
    out = results / "tinyfail" / "dem"
    rc, lines = _rollcomp(results, "dem", scene)
    _assert_stopped(rc, lines, 1, "failed: t = ")
    assert "overlap" in lines[-1]
    _assert_nothing_complete(out)
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "failed" and "exceeds max_overlap" in m["error"] and m["checkpoint_t"] is not None
    _assert_cg_refuses(results, scene)
    rc2, lines2 = _rollcomp(results, "dem", scene)             # resumes from the last checkpoint, fails alike
    assert rc2 == 1 and any(f"t = {m['checkpoint_t']:.4f} s: resumed" in ln for ln in lines2), "\n".join(lines2)
    assert lines2[-1] == lines[-1]
    _assert_nothing_complete(out)
    # another DEM value: the checkpoint is set aside with the reason (stopped at once by SIGTERM)
    scene = _scene(tmp_path, "tinyfail", max_overlap=0.6)
    rc3, lines3 = _rollcomp(results, "dem", scene, signal_at="starting again at t = 0", sig=signal.SIGTERM)
    assert any("dem.max_overlap: 0.1 -> 0.6" in ln for ln in lines3), "\n".join(lines3)
    _assert_stopped(rc3, lines3, 143, "interrupted by SIGTERM")
    _assert_nothing_complete(out)


def test_interrupted_fem_stops_cleanly_after_its_first_checkpoint(tmp_path):
    """PETSc would catch SIGTERM itself and abort through MPI; the FEM (uniform inlet: no DEM needed) stops like the
    DEM."""
    scene = _scene(tmp_path, "tinyfem", fem_inlet="uniform")
    results = tmp_path / "results"
    out = results / "tinyfem" / "fem"
    rc, lines = _rollcomp(results, "fem", scene, sig=signal.SIGTERM, signal_on_file=out / "checkpoint.npz")
    assert rc == 143, "\n".join(lines)
    assert not any("Traceback" in ln or "PETSC ERROR" in ln for ln in lines), "\n".join(lines)
    assert lines[-1].startswith("rollcomp fem: interrupted by SIGTERM") and "resumes from its checkpoint" in lines[-1]
    assert not (out / "nip.h5").exists()
    assert json.loads((out / "metrics.json").read_text())["status"] == "interrupted"
