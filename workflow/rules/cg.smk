rule cg:
    input:
        particles=rules.dem.output.particles,
        throughput=rules.dem.output.throughput,
    output:
        fields=f"{R}/cg/inlet_fields.h5",
        profiles=f"{R}/cg/profiles.h5",
        metrics=f"{R}/cg/metrics.json",
    params:
        scene=CG_VALUES,
    threads: workflow.cores
    resources:
        mem_mb=4000,
    log:
        f"{R}/logs/cg.log",
    benchmark:
        f"{R}/benchmarks/cg.tsv"
    shell:
        logged(f"NUMBA_NUM_THREADS={{threads}} ROLLCOMP_PROGRESS=log {ROLLCOMP} cg {SCENE_FILE}")
