# Chapter-2 periodic screw conveyor sweep (thesis figs. 2.4-2.14): dem.scenes.conveyor per sweep point.
#   snakemake -c2 conveyor_quick      quick variant (1 pitch, short runs, coarse ε; about an hour on 2 cores) and
#                                     the registered fig2_* figures (results/<scene>/figures/)
#   snakemake -c2 conveyor_full       the thesis' study (5 pitches, ε 5 %..100 % in 5 % steps, 10 s + 10 s)
# The scene is config["conveyor_scene"] (default scenes/conveyor_ch2.yaml), independent of config["scene"].
# One settled bed per (variant, shaft radius) is cut at every ε of that shaft (as the thesis fills, settles, cuts).
# Needs common.smk (scene_values conventions); sweep definitions live in dem.scenes.conveyor.SWEEPS.
import shlex as _shlex
from pathlib import Path
import sys as _sys

from dem.scenes.conveyor import SWEEPS as CONVEYOR_SWEEPS, sweep_args as _conv_args, sweep_points as _conv_points

CONVEYOR_SCENE = config.get("conveyor_scene", str(Path(workflow.basedir) / "scenes" / "conveyor_ch2.yaml"))
try:
    _CONV = load_scene(CONVEYOR_SCENE)
except SceneError as exc:
    sys.exit(str(exc))
RCONV = f"results/{_CONV.name}/conveyor"
_CONV_FILE = _shlex.quote(CONVEYOR_SCENE)
_PY = _shlex.quote(_sys.executable)
_CONV_VALUES = json.dumps(_CONV.model_dump(mode="json"), sort_keys=True)


def _conv_point_paths(variant):
    return [f"{RCONV}/{variant}/RS{p['rs']}_mu{p['mu']}_w{p['rpm']}_f{p['fill']}/point.json"
            for p in _conv_points(variant)]


_NUM = r"[0-9.eE+-]+"
wildcard_constraints:
    cvariant="|".join(CONVEYOR_SWEEPS),
    crs=_NUM,
    cmu=_NUM,
    crpm=_NUM,
    cfill=_NUM,


rule conveyor_settle:
    """Fill the conveyor of shaft radius rs, settle it under gravity with the screw at rest."""
    output:
        f"{RCONV}/{{cvariant}}/settled_RS{{crs}}.npz",
    params:
        scene=_CONV_VALUES,
        args=lambda wc: _conv_args(wc.cvariant),
    threads: 1
    log:
        f"{RCONV}/{{cvariant}}/logs/settle_RS{{crs}}.log",
    benchmark:
        f"{RCONV}/{{cvariant}}/benchmarks/settle_RS{{crs}}.tsv"
    shell:
        logged(f"NUMBA_NUM_THREADS={{threads}} {_PY} -m dem.scenes.conveyor {_CONV_FILE} --settle-only "
               f"--shaft-radius {{wildcards.crs}} --settled {{output}} --out $(dirname {{output}}) "
               f"--threads {{threads}} {{params.args}}")


rule conveyor_point:
    """One sweep point: cut the settled bed at ε = 2 fill − 1, run the screw at rpm, measure (point.json)."""
    input:
        f"{RCONV}/{{cvariant}}/settled_RS{{crs}}.npz",
    output:
        f"{RCONV}/{{cvariant}}/RS{{crs}}_mu{{cmu}}_w{{crpm}}_f{{cfill}}/point.json",
    params:
        scene=_CONV_VALUES,
        args=lambda wc: _conv_args(wc.cvariant),
    threads: 1
    log:
        f"{RCONV}/{{cvariant}}/logs/RS{{crs}}_mu{{cmu}}_w{{crpm}}_f{{cfill}}.log",
    benchmark:
        f"{RCONV}/{{cvariant}}/benchmarks/RS{{crs}}_mu{{cmu}}_w{{crpm}}_f{{cfill}}.tsv"
    shell:
        logged(f"NUMBA_NUM_THREADS={{threads}} {_PY} -m dem.scenes.conveyor {_CONV_FILE} --settled {{input}} "
               f"--shaft-radius {{wildcards.crs}} --mu-pc {{wildcards.cmu}} --omega-rpm {{wildcards.crpm}} "
               f"--fill {{wildcards.cfill}} --out $(dirname {{output}}) --threads {{threads}} {{params.args}}")


rule conveyor_sweep:
    """All points of a variant gathered into sweep.json, the issue's checks into checks.json, and the figures."""
    input:
        lambda wc: _conv_point_paths(wc.cvariant),
    output:
        sweep=f"{RCONV}/{{cvariant}}/sweep.json",
        checks=f"{RCONV}/{{cvariant}}/checks.json",
        figures=directory(f"{RCONV}/{{cvariant}}/figures"),
    log:
        f"{RCONV}/{{cvariant}}/logs/sweep.log",
    benchmark:
        f"{RCONV}/{{cvariant}}/benchmarks/sweep.tsv"
    shell:
        logged(f"{_PY} -m pipeline.figures.conveyor --out $(dirname {{output.sweep}}) {{input}}")


from pipeline.figures import CONVEYOR_FIGURES as _CONV_FIGS

_CONV_FIG_NAMES = list(_CONV_FIGS)


rule conveyor_figures:
    """The registered chapter-2 figures (pipeline.figures.CONVEYOR_FIGURES, fig2_*) from the quick sweep, in
    results/<conveyor scene>/figures/ (rollcomp figures)."""
    input:
        f"{RCONV}/quick/sweep.json",
    output:
        expand(f"results/{_CONV.name}/figures/{{fig}}.png", fig=_CONV_FIG_NAMES),
    log:
        f"{RCONV}/quick/logs/registry_figures.log",
    shell:
        logged(f"{_PY} -m pipeline.cli --results results figures {_CONV_FILE} --only {','.join(_CONV_FIG_NAMES)}")


rule conveyor_quick:
    """Quick conveyor sweep (about an hour on 2 cores) and the registered fig2_* figures."""
    input:
        f"{RCONV}/quick/sweep.json",
        expand(f"results/{_CONV.name}/figures/{{fig}}.png", fig=_CONV_FIG_NAMES),


rule conveyor_full:
    """The thesis' full conveyor sweep (documented in docs/conveyor.md; days of CPU time)."""
    input:
        f"{RCONV}/full/sweep.json",
