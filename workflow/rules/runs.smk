# The learning runs: every algorithm against every simulated-human model, task
# and seed that `runs.grid` lists (config.yaml).  A killed run resumes from its
# state.pkl when the rule runs again; metrics.csv and run.json appear only when
# the run is complete.


rule run:
    input:
        demos=f"{RESULTS}/demos/{{task}}.hdf5",
        expert=f"{RESULTS}/experts/{{task}}/selected.json",
        fitted=f"{RESULTS}/humans/fitted.json",
    output:
        metrics=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}/metrics.csv",
        record=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}/run.json",
        checkpoint=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}/final.msgpack",
        takeovers=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}/takeovers.parquet",
        takeover_points=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}/takeover_points.csv",
    params:
        settings=run_job_json,
        expert_dir=expert_dir_of,
        out_dir=f"{RESULTS}/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}",
        scale=SCALE,
    threads: CFG["runs"]["threads"]
    resources:
        **job_resources("run"),
    log:
        f"{RESULTS}/logs/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/runs/{{task}}/{{algorithm}}/{{human}}/seed{{seed}}.tsv"
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench run --task {wildcards.task} --algorithm {wildcards.algorithm} --human {wildcards.human} "
        "--seed {wildcards.seed} --demos {input.demos} --expert-dir {params.expert_dir} --fitted {input.fitted} "
        "--settings '{params.settings}' --out-dir {params.out_dir} --scale-label {params.scale} "
        "--threads {threads} > {log} 2>&1"
