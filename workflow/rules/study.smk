# the generated accuracy-cost tables: a dated measurement record (docs/accuracy-cost.md is the reference page)
TABLES_PAGE = "docs/notes/2026-12-accuracy-cost-tables.md"


rule accuracy_cost:
    """Fidelity ladders of every stage: error against wall time (pipeline/study/), CSV, plots and a table."""
    input:
        rules.cg.output.fields,
    output:
        csv=f"{R}/study/accuracy_cost.csv",
        md=f"{R}/study/accuracy-cost.md",
        plots=expand(f"{R}/study/accuracy_cost_{{stage}}.png", stage=["dem", "cg", "fem"]),
    params:
        scene=scene_values("dem", "cg", "fem", "particles", "effects"),
    threads: workflow.cores
    log:
        f"{R}/logs/accuracy_cost.log",
    benchmark:
        f"{R}/benchmarks/accuracy_cost.tsv"
    shell:
        # --config study_quick=1: two rungs per ladder (the cheap configuration, e.g. the tiny scene in minutes)
        f"ROLLCOMP_PROGRESS=log {ROLLCOMP} study accuracy-cost {SCENE_FILE} "
        f"{'--quick ' if config.get('study_quick') else ''}--docs {{output.md}} > {{log}} 2>&1"


rule accuracy_cost_docs:
    """The study above, then this scene's generated part of TABLES_PAGE (between its BEGIN/END GENERATED markers; the
    hand-written reading outside them is kept) with the plots and the CSV in docs/img/. The doc is not a
    declared output (Snakemake would delete it before the job): the stamp file is."""
    input:
        csv=rules.accuracy_cost.output.csv,
    output:
        stamp=f"{R}/study/docs_spliced.txt",
    log:
        f"{R}/logs/accuracy_cost_docs.log",
    shell:
        f"{ROLLCOMP} study accuracy-cost {SCENE_FILE} --from-csv {{input.csv}} --splice {TABLES_PAGE} --img docs/img "
        "> {output.stamp} 2> {log}"


rule accuracy_cost_docs_from_data:
    """Regenerate this scene's part of TABLES_PAGE and its plots from the committed CSV
    (docs/img/accuracy_cost_<scene>.csv) without running any rung: seconds."""
    input:
        csv=f"docs/img/accuracy_cost_{SCENE.name.removeprefix('b050h_')}.csv",
    output:
        stamp=f"{R}/study/docs_from_data.txt",
    log:
        f"{R}/logs/accuracy_cost_docs_from_data.log",
    shell:
        f"{ROLLCOMP} study accuracy-cost {SCENE_FILE} --from-csv {{input.csv}} --splice {TABLES_PAGE} --img docs/img "
        "> {output.stamp} 2> {log}"
