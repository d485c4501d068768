# Live interventions from a person: a keyboard or SpaceMouse at this machine, with
# robosuite's viewer open, supervising the task's pi_h.  Not part of `rule all`
# (it needs a person); ask for the file by name, one participant at a time:
#   snakemake --cores 1 results/<scale>/humans/collected/lift/P1.parquet
# Settings: config humans.collect.device (keyboard | spacemouse, default keyboard)
# and humans.collect.episodes (default 5).


COLLECT = HUMANS["collect"]


rule collect_interventions:
    input:
        expert=f"{RESULTS}/experts/{{task}}/selected.json",
    output:
        f"{RESULTS}/humans/collected/{{task}}/{{participant}}.parquet",
    wildcard_constraints:
        participant="[A-Za-z0-9_.-]+",
    params:
        expert_dir=expert_dir_of,
        device=COLLECT["device"],
        episodes=COLLECT["episodes"],
    log:
        f"{RESULTS}/logs/humans/collected/{{task}}/{{participant}}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        # tee: the person follows the progress lines while the log keeps them.
        "steerbench collect-interventions --task {wildcards.task} --expert-dir {params.expert_dir} "
        "--device {params.device} --participant {wildcards.participant} --episodes {params.episodes} "
        "--fixed-init --render --out {output} 2>&1 | tee {log}"
