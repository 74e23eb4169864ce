"""How a long run reports its progress: one display per stage, over the stage's simulated time.

The mode (every stage asks :func:`progress_mode`, so the rule is one):

- ``bar``: one bar on an interactive terminal, redrawn in place, labelled with the stage and its phase, with the
  elapsed time and an ETA from the simulated-time rate; it reaches 100 % when the stage ends;
- ``log``: a plain line every ``ROLLCOMP_PROGRESS_EVERY`` seconds of wall time (default 30) and one per phase
  change; chosen with ``ROLLCOMP_PROGRESS=log`` (what the Snakemake rules set) and the default when standard error
  is not a terminal;
- ``off``: nothing (the default when ``CI`` is set, or ``ROLLCOMP_PROGRESS=off``).

A caller may pass the mode itself (``"bar"``, ``"log"``, ``"off"``: it wins, e.g. an inner loop silenced by the
stage that owns the display); a boolean only chooses between ``bar`` and ``off`` when ``ROLLCOMP_PROGRESS`` is unset.
"""
from __future__ import annotations

import math
import os
import sys
import time

__all__ = ["progress_mode", "progress_enabled", "StageProgress", "format_duration"]

MODES = ("bar", "log", "off")


def progress_mode(flag=None, stream=None) -> str:
    """'bar', 'log' or 'off': a mode string ``flag`` first, then ``ROLLCOMP_PROGRESS``, then a boolean ``flag``
    (True: bar, False: off), then ``CI`` (off), then whether ``stream`` (standard error) is a terminal."""
    if isinstance(flag, str) and flag in MODES:
        return flag
    env = os.environ.get("ROLLCOMP_PROGRESS", "").lower()
    if env in MODES:
        return env
    if flag is not None:
        return "bar" if flag else "off"
    if os.environ.get("CI"):
        return "off"
    stream = sys.stderr if stream is None else stream
    return "bar" if _isatty(stream) else "log"


def progress_enabled(flag=None) -> bool:
    return progress_mode(flag) != "off"


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def format_duration(s: float) -> str:
    """'m:ss' or 'h:mm:ss'; '?' when unknown."""
    if s is None or not math.isfinite(s) or s < 0:
        return "?"
    s = int(round(s))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


def _columns(stream, fallback: int = 80) -> int:
    """Width of the terminal behind ``stream``; ``fallback`` when it reports none (0 columns) or is no terminal."""
    try:
        cols = os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError):
        cols = 0
    return cols if cols > 0 else fallback


class StageProgress:
    """The progress of one stage over simulated time ``[t0, total]`` (s).

    ``update(t, phase, info)`` after each chunk of simulation; ``set_total(total)`` when the stage learns its end
    (a time beyond ``total`` raises the total, so the fraction never exceeds 1); ``above(write, text)`` for a log
    line while the bar shows; ``close(done=True)`` at the end: a finished stage shows 100 %. ``clock`` and ``stream`` are injectable (tests use a fake clock)."""

    def __init__(self, total: float, *, t0: float = 0.0, stage: str = "DEM", flag=None, stream=None,
                 clock=time.monotonic, every: float | None = None, redraw: float = 0.2):
        self.stream = sys.stderr if stream is None else stream
        self.mode = progress_mode(flag, self.stream)
        self.stage, self.t0, self.clock = stage, float(t0), clock
        self.total = max(float(total), self.t0)
        self.every = float(os.environ.get("ROLLCOMP_PROGRESS_EVERY", "30")) if every is None else float(every)
        self.redraw = float(redraw)
        self.wall0 = clock()
        self.t, self.phase, self.info = self.t0, "", ""
        self._next_line = self.wall0 + self.every
        self._last_draw = -math.inf
        self._logged_t = None
        self._closed = False

    # ------------------------------------------------------------------ state
    @property
    def fraction(self) -> float:
        span = self.total - self.t0
        return 1.0 if span <= 0 else min(1.0, max(0.0, (self.t - self.t0) / span))

    def elapsed(self) -> float:
        return self.clock() - self.wall0

    def eta(self) -> float:
        """Seconds of wall time left at the rate so far (NaN before any simulated time has passed)."""
        f = self.fraction
        if f <= 0:
            return math.nan
        return self.elapsed() * (1 - f) / f

    def set_total(self, total: float) -> None:
        self.total = max(float(total), self.t0)

    def update(self, t: float, phase: str | None = None, info: str = "") -> None:
        if self._closed:
            return
        self.t = float(t)
        if self.t > self.total:
            self.total = self.t
        changed = phase is not None and phase != self.phase
        if phase is not None:
            self.phase = phase
        self.info = info
        now = self.clock()
        if self.mode == "bar":
            if changed or now - self._last_draw >= self.redraw:
                self._draw(now)
        elif self.mode == "log":
            if changed or now >= self._next_line:
                self._next_line = now + self.every
                self._line()

    def above(self, write, text: str) -> None:
        """``write(text)`` (a log line) without tearing the bar: the bar's line is cleared first, redrawn after."""
        drawn = self.mode == "bar" and not self._closed and self._last_draw > -math.inf
        if drawn:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
        write(text)
        if drawn:
            self._draw(self.clock())

    def close(self, done: bool = True) -> None:
        """End the display; ``done``: the stage finished, the bar shows 100 % (a stopped stage keeps its value)."""
        if self._closed:
            return
        if done:   # the stage ended at t: that is its whole span
            if self.t > self.t0:
                self.total = self.t
            else:
                self.t = self.total
        if self.mode == "bar":
            self._draw(self.clock())
            self.stream.write("\n")
            self.stream.flush()
        elif self.mode == "log" and done and self._logged_t != self.t:   # not the last line again
            self._line(final=True)
        self._closed = True

    # ------------------------------------------------------------------ output
    def _label(self) -> str:
        return f"{self.stage} {self.phase}".strip()

    def _line(self, final: bool = False) -> None:
        self._logged_t = self.t
        f = self.fraction
        tail = "done" if final else f"ETA {format_duration(self.eta())}"
        extra = f", {self.info}" if self.info else ""
        self.stream.write(f"{self._label()}: t = {self.t:.4g}/{self.total:.4g} s ({100 * f:.0f} %){extra}, "
                          f"elapsed {format_duration(self.elapsed())}, {tail}\n")
        self.stream.flush()

    def _draw(self, now: float) -> None:
        self._last_draw = now
        f = self.fraction
        left = f"{self._label()} {100 * f:3.0f}%|"
        right = (f"| t={self.t:.4g}/{self.total:.4g} s [{format_duration(self.elapsed())}<"
                 f"{format_duration(self.eta())}]" + (f" {self.info}" if self.info else ""))
        width = _columns(self.stream) - 1      # the last column would wrap on some terminals
        n = max(10, min(40, width - len(left) - len(right)))
        filled = int(round(f * n))
        line = (left + "█" * filled + " " * (n - filled) + right)[:max(width, 1)]
        self.stream.write("\r" + line + "\x1b[K")    # clear what a longer line left behind
        self.stream.flush()
