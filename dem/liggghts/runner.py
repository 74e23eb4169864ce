"""Run a LIGGGHTS deck (serially or with ``mpirun -np N``) and read its timing from the log.

Timing: LIGGGHTS prints, after every ``run``, ``Loop time of T on P procs for S steps with N atoms``; the cost per
particle-step is T / (S N) (s), reported in µs.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["LiggghtsNotFound", "LiggghtsFailed", "LoopTiming", "RunResult", "find_liggghts", "run_liggghts",
           "liggghts_command", "parse_loop_times", "INSTALL_HINT"]

INSTALL_HINT = "install it with: apt-get install liggghts  (Debian/Ubuntu package, LIGGGHTS-PUBLIC 3.8)"
_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


class LiggghtsNotFound(RuntimeError):
    """No LIGGGHTS executable (or no mpirun for np > 1) on PATH."""


class LiggghtsFailed(RuntimeError):
    """LIGGGHTS exited with an error; the message quotes its ERROR line and the log path."""


@dataclass(frozen=True)
class LoopTiming:
    seconds: float
    procs: int
    steps: int
    atoms: int

    @property
    def us_per_particle_step(self) -> float:
        return 1e6 * self.seconds / (self.steps * self.atoms) if self.steps and self.atoms else float("nan")


@dataclass(frozen=True)
class RunResult:
    deck_dir: Path
    log: Path
    wall_s: float
    loops: list
    command: list


def find_liggghts(name: str = "liggghts") -> str:
    exe = os.environ.get("LIGGGHTS_EXE") or shutil.which(name)
    if not exe:
        raise LiggghtsNotFound(f"LIGGGHTS executable {name!r} not found on PATH; {INSTALL_HINT}")
    return exe


def liggghts_command(deck: str = "in.deck", np: int = 1, log: str = "log.liggghts", portable: bool = False) -> list:
    """The command line that runs ``deck`` (relative to its directory) on ``np`` MPI ranks.

    ``portable=True`` gives the plain ``[mpirun -np N] liggghts -in deck ...`` for another machine (a cluster;
    ``--dry-run``) and needs neither LIGGGHTS nor MPI here."""
    if not (isinstance(np, int) and np >= 1):
        raise ValueError(f"np = {np!r}: number of MPI ranks must be an integer >= 1")
    if portable:
        cmd = ["liggghts", "-in", deck, "-log", log, "-echo", "none", "-nocite"]
        return (["mpirun", "-np", str(np)] if np > 1 else []) + cmd
    cmd = [find_liggghts(), "-in", deck, "-log", log, "-echo", "none", "-nocite"]
    if np > 1:
        launcher = shutil.which("mpirun") or shutil.which("mpiexec")
        if not launcher:
            raise LiggghtsNotFound("np > 1 needs mpirun (apt-get install openmpi-bin, pulled in by liggghts)")
        extra = ["--oversubscribe"] if "openmpi" in os.path.realpath(launcher) or _is_openmpi(launcher) else []
        if os.geteuid() == 0 and extra:
            extra.append("--allow-run-as-root")
        cmd = [launcher, *extra, "-np", str(np), *cmd]
    stdbuf = shutil.which("stdbuf")  # line-buffer stdout: LIGGGHTS' ERROR line is lost at MPI_Abort otherwise
    return ([stdbuf, "-oL", "-eL"] if stdbuf else []) + cmd


def _is_openmpi(launcher: str) -> bool:
    try:
        out = subprocess.run([launcher, "--version"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.TimeoutExpired):
        return False
    return "Open MPI" in out or "OpenRTE" in out


def parse_loop_times(log_text: str) -> list:
    return [LoopTiming(float(t), int(p), int(s), int(n)) for t, p, s, n in _LOOP.findall(log_text)]


def run_liggghts(deck_dir, np: int = 1, deck: str = "in.deck", timeout: float | None = None,
                 nice: int = 0) -> RunResult:
    """Run ``deck_dir/deck`` with LIGGGHTS in ``deck_dir``; raises LiggghtsNotFound / LiggghtsFailed.

    ``nice`` > 0 lowers the priority (for long preparatory runs on a shared machine, never for timed runs)."""
    deck_dir = Path(deck_dir)
    if not (deck_dir / deck).is_file():
        raise FileNotFoundError(f"deck {deck_dir / deck} does not exist")
    cmd = liggghts_command(deck, np)
    if nice:
        cmd = ["nice", "-n", str(int(nice)), *cmd]
    log = deck_dir / "log.liggghts"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=deck_dir, capture_output=True, text=True, encoding="utf-8", errors="replace",
                              timeout=timeout, env=env)
    except subprocess.TimeoutExpired as exc:
        raise LiggghtsFailed(f"LIGGGHTS did not finish within {timeout} s ({deck_dir / deck})") from exc
    wall = time.perf_counter() - t0
    text = log.read_text(errors="replace") if log.exists() else ""
    err = [ln for ln in (text + "\n" + proc.stdout + "\n" + proc.stderr).splitlines() if "ERROR" in ln]
    if proc.returncode != 0 or err:
        detail = err[0] if err else "no ERROR line was printed (output lost at MPI_Abort?)"
        raise LiggghtsFailed(f"LIGGGHTS failed (exit {proc.returncode}) on {deck_dir / deck}: {detail}; log: {log}")
    return RunResult(deck_dir, log, wall, parse_loop_times(text), cmd)
