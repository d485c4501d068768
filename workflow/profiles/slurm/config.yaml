# A Slurm cluster through the executor plugin (`pip install -e ".[slurm]"`), then
# `snakemake --profile workflow/profiles/slurm --config scale=paper`.  CPUs only; every rule's runtime,
# mem_mb and cpus_per_task come from config.yaml's `resources` block at the scale (README, "On a cluster").
executor: slurm
jobs: 200
latency-wait: 60
rerun-incomplete: true
keep-incomplete: true   # a killed expert keeps its partial eval.csv; the rerun resumes from state.pkl
retries: 2              # a job cancelled or timed out (scancel, preemption, its runtime) is resubmitted
                        # at once and resumes from its state.pkl (benchmarks/slurm_local.sh tests it)
keep-going: true
printshellcmds: true
