"""The ``rollcomp`` command line (top floor: with ``pipeline.stages``, which runs one stage, the only code besides
the Snakefile that knows every stage).

    rollcomp check SCENE            validate a scene and print it with every default filled in
    rollcomp dem|cg|fem SCENE       run one stage; outputs in results/<scene name>/<stage>/
    rollcomp conveyor SCENE         one point of the chapter-2 conveyor (or its settled bed); results/<scene>/conveyor/
    rollcomp figures SCENE          the thesis figures the outputs allow, in results/<scene name>/figures/
    rollcomp report SCENE           results/<scene name>/report.md and .html from metrics and figures
    rollcomp run SCENE              every stage that exists, in order, then the figures and the report
    rollcomp verify [STAGE] [--json] [--quick] [--list]   physics checks (docs/verification.md)
    rollcomp study accuracy-cost SCENE   fidelity ladders: error against wall time (docs/accuracy-cost.md)
    rollcomp effects | schema       the effects registry / the scene reference as Markdown

Exit codes: 0 success, 1 failure of a computation or a verification case, 2 bad input (scene, arguments, a stage
that is not built yet, an input file that is missing, incomplete or from a failed run), 130 / 143 stopped by SIGINT /
SIGTERM (one line: where it stopped and how to resume; pipeline/interrupt.py).

Modules: ``parser`` (the arguments of every command), ``main`` (dispatch and exit codes), ``preflight`` (the
refusals of the whole chain, ``check``), ``commands`` (the stage, figure, report and run commands), ``conveyor``,
``verify``, ``study``.
"""
import h5py  # noqa: F401  -- before any dolfinx import: the dolfinx wheel's HDF5 otherwise breaks h5py

from ..stages import STAGES
from .main import main
from .preflight import preflight_problems
from .verify import VERIFY

__all__ = ["main", "STAGES", "VERIFY", "preflight_problems"]
