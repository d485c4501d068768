# Human intervention data and the models fitted to it (Section 4 of the paper):
# the synthetic panel's log (or a configured file), the signals table (V*, Q*
# and the other gate inputs at every logged step), and the fitted gates with
# the takeover-length distribution that later runs read (humans/fitted.json).


rule panel:
    input:
        expert=f"{RESULTS}/experts/{{task}}/selected.json",
    output:
        f"{RESULTS}/humans/panel/{{task}}.parquet",
    params:
        expert_dir=expert_dir_of,
        settings=json.dumps(HUMANS["panel"]),
    resources:
        **job_resources("panel"),
    log:
        f"{RESULTS}/logs/humans/panel/{{task}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/humans/panel/{{task}}.tsv"
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench panel --task {wildcards.task} --expert-dir {params.expert_dir} "
        "--settings '{params.settings}' --out {output} > {log} 2>&1"


rule human_signals:
    input:
        data=human_data_file,
        expert=f"{RESULTS}/experts/{{task}}/selected.json",
    output:
        f"{RESULTS}/humans/signals/{{task}}.parquet",
    params:
        expert_dir=expert_dir_of,
        participant=human_participant_argument,
    resources:
        **job_resources("human_signals"),
    log:
        f"{RESULTS}/logs/humans/signals/{{task}}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench human-signals --data {input.data} --task {wildcards.task} {params.participant} "
        "--expert-dir {params.expert_dir} --out {output} > {log} 2>&1"


rule fit_humans:
    input:
        signals_files(),
    output:
        fit=f"{RESULTS}/humans/fitted.json",
        table=report(f"{RESULTS}/figures/table1.csv", caption="../report/target.rst", category=SCALE_REPORT_CATEGORY,
                     labels={"target": "table1", "file": "table"}),
        markdown=f"{RESULTS}/figures/table1.md",
        candidates=report(f"{RESULTS}/figures/human_candidates.csv", caption="../report/target.rst",
                          category=SCALE_REPORT_CATEGORY, labels={"target": "human_candidates", "file": "table"}),
        candidates_markdown=f"{RESULTS}/figures/human_candidates.md",
    params:
        signals=signals_arguments,
        settings=fit_settings_json(SCALE),
        scale=SCALE,
        title="Table 1 and the stagnation candidates",
        shows=f"{TARGETS['table1'].shows}; and {TARGETS['human_candidates'].shows}",
    resources:
        **job_resources("fit_humans"),
    log:
        f"{RESULTS}/logs/humans/fit.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench fit-humans --signals {params.signals} --settings '{params.settings}' "
        "--out-table {output.table} --out-fit {output.fit} --out-candidates {output.candidates} "
        "--scale {params.scale} > {log} 2>&1"
