# Snakemake configuration: which scene to run. Override with --config scene=scenes/OTHER.yaml
scene: scenes/b050h_quick.yaml
