# Example Snakemake profile for a Slurm cluster (needs: pip install snakemake-executor-plugin-slurm).
#   snakemake --profile workflow/profiles/slurm-example --config scene=scenes/b050h_paper.yaml
executor: slurm
jobs: 20
latency-wait: 60
default-resources:
  slurm_partition: standard
  runtime: 1440          # minutes
  mem_mb: 8000
set-threads:
  dem: 32
set-resources:
  fem:
    tasks: 8             # with --config fem_ranks=8 the FEM rule runs mpiexec -n 8
