rule report:
    input:
        rules.figures.input,
        f"{R}/dem/metrics.json",
        f"{R}/cg/metrics.json",
        f"{R}/fem/metrics.json",
    output:
        md=f"{R}/report.md",
        html=f"{R}/report.html",
    params:
        scene=FIG_VALUES,
    log:
        f"{R}/logs/report.log",
    benchmark:
        f"{R}/benchmarks/report.tsv"
    shell:
        logged(f"{ROLLCOMP} report {SCENE_FILE}")
