"""Interruption by SIGINT (Ctrl-C) or SIGTERM (a killed job, a time limit): a clean stop, exit code 128 + signal.

The rule: a signal only records itself (:func:`pending`) and, outside a :func:`deferred` block, raises
:class:`Interrupted` at once (pure-Python stages: their writers are atomic and remove their temporary files as it
unwinds). Inside a :func:`deferred` block (the DEM's loop around compiled Numba kernels, where an exception raised by
a handler surfaces as a ``SystemError`` chain or is swallowed by a weakref callback) nothing is raised: the stage
polls :func:`pending` between kernel chunks and calls :func:`check` at a point where it can stop cleanly. A second
signal raises at once even there. :class:`Interrupted` is a ``KeyboardInterrupt``; ``str()`` is the one line the
CLI prints: where the stage stopped and how to resume.

Handlers are active only inside :func:`handling` (the CLI wraps each command in it; the previous handlers come back
after), so a stage called from Python keeps Python's default behaviour. PETSc (the FEM) would replace them with its
own, which aborts through MPI: ``handling`` adds ``-no_signal_handler`` to ``PETSC_OPTIONS`` before PETSc starts.
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

__all__ = ["Interrupted", "handling", "deferred", "pending", "check", "signal_name"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = {"signum": None, "defer": 0, "active": False}


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


class Interrupted(KeyboardInterrupt):
    """The run was stopped by ``signum``; ``where`` (where it stopped) and ``resume`` (how to go on) make the line."""

    def __init__(self, signum: int, where: str = "", resume: str = ""):
        self.signum = int(signum)
        self.where = where
        self.resume = resume
        super().__init__(self.line())

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def line(self) -> str:
        s = f"interrupted by {signal_name(self.signum)}"
        if self.where:
            s += f" {self.where}"
        if self.resume:
            s += f"; {self.resume}"
        return s

    def __str__(self) -> str:
        return self.line()


def _handler(signum, frame):
    first = _state["signum"] is None
    if first:
        _state["signum"] = int(signum)
    if not first or not _state["defer"]:
        raise Interrupted(_state["signum"])


def pending() -> int | None:
    """The signal received (the first one), or None."""
    return _state["signum"]


def check(where: str = "", resume: str = "") -> None:
    """Raise :class:`Interrupted` if a signal was received (a safe point of a :func:`deferred` stage)."""
    if _state["signum"] is not None:
        raise Interrupted(_state["signum"], where, resume)


@contextlib.contextmanager
def deferred():
    """Within this block a (first) signal is only recorded; the code polls :func:`pending` / calls :func:`check`."""
    _state["defer"] += 1
    try:
        yield
    finally:
        _state["defer"] -= 1


def _unraisable(hook):
    """An Interrupted raised where Python cannot propagate it (a weakref callback, a __del__) is not reported: the
    signal stays recorded and the next check stops the command."""
    def quiet(u):
        if not isinstance(u.exc_value, Interrupted):
            hook(u)
    return quiet


@contextlib.contextmanager
def handling():
    """Install the SIGINT/SIGTERM handlers for the block (main thread only; otherwise a no-op)."""
    if threading.current_thread() is not threading.main_thread() or _state["active"]:
        yield
        return
    old = {s: signal.getsignal(s) for s in _SIGNALS}
    petsc = os.environ.get("PETSC_OPTIONS", "")
    if "-no_signal_handler" not in petsc:
        os.environ["PETSC_OPTIONS"] = f"{petsc} -no_signal_handler".strip()
    _state.update(signum=None, defer=0, active=True)
    old_hook = sys.unraisablehook
    sys.unraisablehook = _unraisable(old_hook)
    for s in _SIGNALS:
        signal.signal(s, _handler)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        sys.unraisablehook = old_hook
        _state.update(signum=None, defer=0, active=False)
