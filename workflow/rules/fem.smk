FEM_RANKS = int(config.get("fem_ranks", 1))
FEM_LAUNCH = f"mpiexec -n {FEM_RANKS} " if FEM_RANKS > 1 else ""


def fem_inputs(wildcards):
    return [rules.cg.output.fields] if SCENE.effects.fem.inlet == "cg" else []


rule fem:
    input:
        fem_inputs,
    output:
        nip=f"{R}/fem/nip.h5",
        metrics=f"{R}/fem/metrics.json",
    params:
        scene=FEM_VALUES,
    threads: FEM_RANKS
    resources:
        mem_mb=6000,
    log:
        f"{R}/logs/fem.log",
    benchmark:
        f"{R}/benchmarks/fem.tsv"
    shell:
        logged(f"ROLLCOMP_PROGRESS=log {FEM_LAUNCH}{ROLLCOMP} fem {SCENE_FILE}")
