rule dem:
    output:
        particles=f"{R}/dem/particles.h5",
        throughput=f"{R}/dem/throughput.h5",
        metrics=f"{R}/dem/metrics.json",
    params:
        scene=DEM_VALUES,
    threads: workflow.cores
    resources:
        mem_mb=4000,
    log:
        f"{R}/logs/dem.log",
    benchmark:
        f"{R}/benchmarks/dem.tsv"
    shell:
        logged(f"NUMBA_NUM_THREADS={{threads}} ROLLCOMP_PROGRESS=log {ROLLCOMP} dem {SCENE_FILE}")
