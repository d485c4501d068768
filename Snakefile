# steerbench: the STEER paper's pipeline.  `snakemake --cores 2` runs the whole
# DAG at the scale config.yaml names (smoke by default); `snakemake -n` lists it.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config.yaml"


# Fails before any job runs, naming the offending key.
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"


report: "workflow/report/workflow.rst"


wildcard_constraints:
    task="|".join(ALL_TASKS),
    algorithm=NAME,  # the names config.schema.yaml allows (steerbench/config.py)
    human=f"(?!person(?![a-z0-9_])){NAME}",  # not `person`: a real person's runs are made live, never by a rule
    seed=r"\d+",


include: "workflow/rules/demos.smk"
include: "workflow/rules/experts.smk"
include: "workflow/rules/humans.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/collect.smk"


rule all:
    input:
        report_files() if REPORTING else [demo_files(), expert_files(), human_figure_files(), run_files(),
                                          runs_figure_files()],
    default_target: True
