# A Slurm cluster with GPUs: as the slurm profile, but every job asks for one
# GPU.  Today's only rule (demos) does not need it; per-rule GPU requests come
# with the training rules.
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
keep-incomplete: true   # a killed expert keeps its partial eval.csv; the rerun resumes from state.pkl
keep-going: true
printshellcmds: true
default-resources:
  runtime: 720
  mem_mb: 16000
  cpus_per_task: 4
  slurm_extra: "'--gres=gpu:1'"
