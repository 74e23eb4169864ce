"""``rollcomp`` (``main``): parse, run the command, and turn its outcome into the exit code: 0 success, 1 a failed
computation or verification case, 2 bad input (``SceneError``, ``UsageError``, ``ValueError`` of a stage), 130 /
143 a stop by SIGINT / SIGTERM with one line saying where and how to go on (pipeline/interrupt.py)."""
from __future__ import annotations

import sys
import traceback

from .. import interrupt
from ..scene import SceneError
from ..stages import STAGES, UsageError, log
from .parser import build_parser

__all__ = ["main"]

#: the commands whose interruption names the rerun that resumes them
RERUNNABLE = (*STAGES, "conveyor", "run")


def _interrupted(args, signum: int, where: str = "", resume: str = "") -> int:
    """One line for a command stopped by a signal (where, how to go on); the exit code 128 + signal."""
    exc = interrupt.Interrupted(signum, where, resume)
    line = f"rollcomp {args.command}: {exc}"
    scene = getattr(args, "scene", None)
    if scene and args.command in RERUNNABLE:
        line += f" (rerun: rollcomp {args.command} {scene})" if where or resume else \
            f"; no output of the interrupted step was completed (rerun: rollcomp {args.command} {scene})"
    log(line)
    return exc.exit_code


def _is_stage_failure(exc) -> bool:
    """A computation that stopped on its own guard (the DEM's overlap or non-finite watch): one line, exit 1."""
    eng = sys.modules.get("dem.engine")
    return eng is not None and isinstance(exc, eng.SimulationError)


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    with interrupt.handling():  # SIGINT/SIGTERM: a clean stop, exit 130/143 (pipeline/interrupt.py)
        code = _dispatch(args)
        if code < 128 and interrupt.pending() is not None:   # the signal came as the command finished
            return _interrupted(args, interrupt.pending(), "after the command had finished",
                                "its outputs are complete")
        return code


def _dispatch(args) -> int:
    try:
        return int(args.func(args) or 0)
    except interrupt.Interrupted as exc:
        return _interrupted(args, exc.signum, exc.where, exc.resume)
    except KeyboardInterrupt:
        if interrupt.pending() is not None:
            return _interrupted(args, interrupt.pending())
        log(f"rollcomp {args.command}: interrupted")
        return 130
    except SceneError as exc:
        log(str(exc))
        return 2
    except UsageError as exc:
        log(f"rollcomp {args.command}: {exc}")
        return 2
    except ValueError as exc:  # input errors raised by the stages name key, value and what is allowed
        log(f"rollcomp {args.command}: error: {exc}")
        return 2
    except Exception as exc:
        if interrupt.pending() is not None:   # an error that the signal caused on its way through compiled code
            return _interrupted(args, interrupt.pending())
        if _is_stage_failure(exc):
            log(f"rollcomp {args.command}: failed: {exc} (metrics.json has the status and the cause)")
            return 1
        traceback.print_exc()
        return 1
