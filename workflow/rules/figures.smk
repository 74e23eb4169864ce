from pipeline.figures import FIGURES

FIGURE_NAMES = list(FIGURES)


def figure_inputs(wildcards):
    return [f"{R}/{need}" for need in FIGURES[wildcards.fig].needs]


rule figure:
    """One thesis figure, e.g. results/<scene>/figures/fig3_15.png for figure 3.15."""
    input:
        figure_inputs,
    output:
        f"{R}/figures/{{fig}}.png",
    wildcard_constraints:
        fig="|".join(FIGURE_NAMES),
    params:
        scene=FIG_VALUES,
    log:
        f"{R}/logs/figures/{{fig}}.log",
    benchmark:
        f"{R}/benchmarks/figures/{{fig}}.tsv"
    shell:
        logged(f"{ROLLCOMP} figures {SCENE_FILE} --only {{wildcards.fig}}")


rule figures:
    """Every figure the pipeline reproduces."""
    input:
        expand(f"{R}/figures/{{fig}}.png", fig=FIGURE_NAMES),
