# A layer over the slurm profile for a small test cluster (benchmarks/slurm_local.sh: one node, 2 CPUs,
# no accounting database): `snakemake --profile workflow/profiles/slurm --profile workflow/profiles/slurm-test`.
# Snakemake 9 merges the profiles key by key, the later winning, so this file holds only what differs.
jobs: 2                  # the node's two CPUs; each job asks for one (cpus_per_task = the rule's threads)
latency-wait: 5          # one machine, one file system: outputs are there when the job ends
# No slurmdbd here, so no accounts to check and nothing for sacct to ask: poll squeue, which keeps a
# finished job for MinJobAge (600 s in the script's slurm.conf, above 3x the first status interval).
slurm-no-account: true   # plugins 2.6.1 and 2.8.0 never read it: they guess an account, fail, submit without
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5   # then +10 s per check with nothing finished (the plugin)
slurm-keep-successful-logs: true   # .snakemake/slurm_logs/: one log per Slurm job, kept as evidence
# No set-resources: the smoke scale's own (config.yaml: 4000 MB, 10 min, one CPU per job) fit the node,
# and a set-resources here would replace the gpu profile's whole block (profiles merge per top-level key).
