# A Slurm cluster with GPUs (`pip install -e ".[slurm]"` where snakemake runs, `".[cuda]"` on the nodes):
# `snakemake --profile workflow/profiles/gpu --config scale=paper`.  As the slurm profile, with one GPU for
# the jobs that train networks (expert, run); demos, the panel, fitting and figures run on CPUs only.
# Each rule's runtime, mem_mb and cpus_per_task come from config.yaml's `resources` block at the scale.
# steerbench turns JAX's preallocation off (steerbench.jax_cache.share_accelerator), so jobs that Slurm
# packs onto one GPU share its memory instead of the first one taking 75 % of it.
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
keep-incomplete: true   # a killed expert keeps its partial eval.csv; the rerun resumes from state.pkl
retries: 2              # a job cancelled or timed out (scancel, preemption, its runtime) is resubmitted
                        # at once and resumes from its state.pkl (benchmarks/slurm_local.sh tests it)
keep-going: true
printshellcmds: true
# The GPU is the plugin's `gres` resource (sbatch --gres=gpu:1): the plugin refuses --gres in slurm_extra
# (a WorkflowError at submission, after which Snakemake 9 hung instead of exiting; docs/cluster.md).
set-resources:
  expert:
    gres: "gpu:1"
  run:
    gres: "gpu:1"
