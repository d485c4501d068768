# A layer over the slurm profile for a small test cluster (benchmarks/slurm_local.sh: one node, 2 CPUs,
# no accounting database): `snakemake --profile workflow/profiles/slurm --profile workflow/profiles/slurm-test`.
# Snakemake 9 merges the profiles key by key, the later winning, so this file holds only what differs.
jobs: 2                  # the node's two CPUs; each job asks for one (cpus_per_task = the rule's threads)
latency-wait: 5          # one machine, one file system: outputs are there when the job ends
# No slurmdbd here, so no accounts to check and nothing for sacct to ask: poll squeue, which keeps a
# finished job for MinJobAge (600 s in the script's slurm.conf, above 3x the first status interval).
slurm-no-account: true
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5   # then +10 s per check with nothing finished (the plugin)
slurm-keep-successful-logs: true   # .snakemake/slurm_logs/: one log per Slurm job, kept as evidence
# The smoke scale's resources (config.yaml) fit this node already (4000 MB, 10 min); asked smaller and
# longer here so that two jobs fit a smaller machine too and a loaded one does not hit the time limit.
set-resources:
  demos: {mem_mb: 2000, runtime: 30}
  expert: {mem_mb: 2000, runtime: 30}
  panel: {mem_mb: 2000, runtime: 30}
  human_signals: {mem_mb: 2000, runtime: 30}
  fit_humans: {mem_mb: 2000, runtime: 30}
  run: {mem_mb: 2000, runtime: 30}
