"""The stage progress display (pipeline.progress): one bar over the stage's simulated time on a terminal that
reaches 100 %, bounded log lines elsewhere. Driven with a fake clock; the terminal cases under a real pty."""
import io
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from pipeline.progress import StageProgress, format_duration, progress_mode

ROOT = Path(__file__).resolve().parents[2]


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _drive(p, clock, n=89, dt=0.01, wall=1.0):
    """The DEM stage's pattern: 89 chunks of 0.01 s, fill -> transient -> gathering, totals learnt on the way."""
    for i in range(1, n + 1):
        clock.t += wall
        t = i * dt
        phase = "fill" if i <= 30 else ("transient" if i <= 60 else "gathering")
        if i == 31:
            p.set_total(2.0)            # the transient budget: an upper bound
        if i == 61:
            p.set_total(0.885)          # the gathering end: the run stops at the first output at or after it
        p.update(t, phase, f"{1000 + i} particles")
    p.close(done=True)


def test_bar_is_one_line_that_reaches_100_percent(monkeypatch):
    monkeypatch.delenv("ROLLCOMP_PROGRESS", raising=False)
    out, clock = io.StringIO(), Clock()
    p = StageProgress(5.0, stage="DEM", flag="bar", stream=out, clock=clock)
    _drive(p, clock)
    text = out.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")          # one bar, redrawn in place
    last = text.rstrip("\n").split("\r")[-1]
    assert "DEM gathering 100%" in last and "<0:00]" in last
    assert "fill" in text and "transient" in text
    assert "-" not in last.split("[")[1]                          # no negative ETA


def test_fraction_never_exceeds_one_and_eta_is_sensible():
    clock = Clock()
    p = StageProgress(1.0, flag="off", clock=clock)
    clock.t = 10.0
    p.update(0.25, "fill")
    assert p.fraction == pytest.approx(0.25) and p.eta() == pytest.approx(30.0)
    p.update(1.5)                                                 # past the estimated end: the total follows
    assert p.fraction == 1.0 and p.total == 1.5 and p.eta() == 0.0


def test_log_lines_are_bounded(monkeypatch):
    monkeypatch.delenv("ROLLCOMP_PROGRESS", raising=False)
    out, clock = io.StringIO(), Clock()
    p = StageProgress(5.0, stage="DEM", flag="log", stream=out, clock=clock, every=30.0)
    _drive(p, clock, n=890, dt=0.001, wall=1.0)                    # 890 s of wall time, 890 updates
    lines = out.getvalue().splitlines()
    assert 3 + 890 // 30 - 2 <= len(lines) <= 3 + 890 // 30 + 1   # one per 30 s, one per phase change, one at the end
    assert "\r" not in out.getvalue()
    assert lines[-1].startswith("DEM gathering: t = 0.89/0.89 s (100 %)")
    assert len({line.split(" s (")[0] for line in lines}) == len(lines)     # no time logged twice


def test_log_line_per_update_ends_without_a_repeat():
    out, clock = io.StringIO(), Clock()
    p = StageProgress(0.9, stage="FEM", flag="log", stream=out, clock=clock, every=0.0)   # the FEM: one per period
    for k in (1, 2, 3):
        clock.t += 3.0
        p.update(0.3 * k, f"period {k}")
    p.close(done=True)
    lines = out.getvalue().splitlines()
    assert len(lines) == 3 and lines[-1].startswith("FEM period 3: t = 0.9/0.9 s (100 %)")


def test_mode_rule(monkeypatch):
    monkeypatch.delenv("ROLLCOMP_PROGRESS", raising=False)
    monkeypatch.delenv("CI", raising=False)
    assert progress_mode(None, io.StringIO()) == "log"            # not a terminal: lines
    monkeypatch.setenv("ROLLCOMP_PROGRESS", "log")
    assert progress_mode(True) == "log"                            # the Snakemake rules' choice wins over a flag
    assert progress_mode("off") == "off"                           # ... but not over an owner silencing its loop
    monkeypatch.delenv("ROLLCOMP_PROGRESS")
    monkeypatch.setenv("CI", "1")
    assert progress_mode(None, io.StringIO()) == "off"
    assert format_duration(3725) == "1:02:05" and format_duration(float("nan")) == "?"


DRIVER = textwrap.dedent("""
    import sys
    sys.path.insert(0, {root!r})
    from pipeline.progress import StageProgress
    p = StageProgress(1.0, stage="DEM", redraw=0.0)
    for i in range(1, 90):
        p.update(i * 0.01, "fill" if i < 30 else "gathering")
    p.close(done=True)
""")


def _run_in_pty(columns):
    pty = pytest.importorskip("pty")
    import fcntl
    import struct
    import termios
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "ROLLCOMP_PROGRESS", "COLUMNS")}
    proc = subprocess.Popen([sys.executable, "-c", DRIVER.format(root=str(ROOT))], stdin=slave, stdout=slave,
                            stderr=slave, env=env, close_fds=True)
    os.close(slave)
    chunks = []
    while True:
        try:
            b = os.read(master, 65536)
        except OSError:                      # EIO: the child closed its end
            break
        if not b:
            break
        chunks.append(b)
    os.close(master)
    assert proc.wait(timeout=30) == 0
    return b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pty")
@pytest.mark.parametrize("columns", [100, 0])
def test_under_a_pseudo_terminal_one_bar_reaches_100_percent(columns):
    text = _run_in_pty(columns)
    assert text.count("\n") == 1, repr(text[-500:])                # one bar; a zero-width terminal prints no blank lines
    last = text.replace("\r\n", "\n").rstrip("\n").split("\r")[-1]
    assert "DEM gathering 100%" in last
    assert "Warning" not in text
    assert len(last.replace("\x1b[K", "")) < (columns or 80)


def test_log_line_while_the_bar_shows_goes_above_it():
    out, clock = io.StringIO(), Clock()
    p = StageProgress(1.0, flag="bar", stream=out, clock=clock)
    p.update(0.5, "fill")
    p.above(lambda m: out.write(m + "\n"), "dem[tiny]: t = 0.5 s: transient")
    p.close()
    text = out.getvalue()
    assert "\r\x1b[Kdem[tiny]: t = 0.5 s: transient\n\rDEM fill" in text and text.count("\n") == 2
