# rollcomp workflow: scene file -> dem -> cg -> fem -> figures -> report.
#   snakemake -c2 --config scene=scenes/b050h_quick.yaml        (default: the quick scene)
#   snakemake -c2 figures / report / accuracy_cost / conveyor_quick
# Every rule calls the per-stage CLI (rollcomp dem|cg|fem|figures|report SCENE), so each stage also runs by hand.
# The scene values a rule depends on are its params: changing one reruns exactly the rules it affects.

from pathlib import Path

from snakemake.utils import validate

configfile: str(Path(workflow.basedir) / "config" / "default.yaml")
validate(config, str(Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"))

include: "workflow/rules/common.smk"
include: "workflow/rules/dem.smk"
include: "workflow/rules/cg.smk"
include: "workflow/rules/fem.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/conveyor.smk"


rule all:
    input:
        f"{R}/report.md",
    default_target: True
