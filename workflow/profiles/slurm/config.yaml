# A Slurm cluster through the executor plugin
# (`pip install snakemake-executor-plugin-slurm`), then
# `snakemake --profile workflow/profiles/slurm --config scale=paper`.
executor: slurm
jobs: 200
latency-wait: 60
rerun-incomplete: true
keep-incomplete: true   # a killed expert keeps its partial eval.csv; the rerun resumes from state.pkl
keep-going: true
printshellcmds: true
default-resources:
  runtime: 240        # minutes
  mem_mb: 8000
  cpus_per_task: 2
