# A Slurm cluster with GPUs: as the slurm profile, with one GPU for each job
# that trains (later rules declare `resources: gpu=1`).
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
keep-going: true
printshellcmds: true
default-resources:
  runtime: 720
  mem_mb: 16000
  cpus_per_task: 4
  slurm_extra: "'--gres=gpu:1'"
