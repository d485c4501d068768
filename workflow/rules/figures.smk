# One rule per figure and table.  results/<scale>/figures/ holds this run's;
# figures/ holds the reproduction at figures.scale (config.yaml), rendered from
# the tables that ship with the repository (shipped/<scale>/), so it takes
# seconds from a fresh clone.  A smoke run never writes figures/.


rule human_figure:
    input:
        signals_files(),
    output:
        pdf=f"{RESULTS}/figures/{{name}}.pdf",
        png=f"{RESULTS}/figures/{{name}}.png",
    wildcard_constraints:
        name="fig2|fig4",
    params:
        signals=signals_arguments,
        scale=SCALE,
    resources:
        **job_resources("figures"),
    log:
        f"{RESULTS}/logs/figures/{{name}}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench figure {wildcards.name} --signals {params.signals} --out {output.pdf} "
        "--scale {params.scale} > {log} 2>&1"


rule table1_reproduction:
    input:
        reproduction_signal_files,
    output:
        table="figures/table1.csv",
        markdown="figures/table1.md",
        candidates="figures/human_candidates.csv",
        candidates_markdown="figures/human_candidates.md",
    params:
        signals=reproduction_signal_arguments,
        settings=fit_settings_json(REPRO),
        scale=REPRO,
    resources:
        **job_resources("figures"),
    log:
        f"results/{REPRO}/logs/figures/table1_reproduction.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench fit-humans --signals {params.signals} --settings '{params.settings}' "
        "--out-table {output.table} --out-candidates {output.candidates} --scale {params.scale} > {log} 2>&1"


rule human_figure_reproduction:
    input:
        reproduction_signal_files,
    output:
        pdf="figures/{name}.pdf",
        png="figures/{name}.png",
    wildcard_constraints:
        name="fig2|fig4",
    params:
        signals=reproduction_signal_arguments,
        scale=REPRO,
    resources:
        **job_resources("figures"),
    log:
        f"results/{REPRO}/logs/figures/{{name}}_reproduction.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench figure {wildcards.name} --signals {params.signals} --out {output.pdf} "
        "--scale {params.scale} > {log} 2>&1"


rule runs_figure:
    input:
        runs_figure_metrics,
    output:
        pdf=f"{RESULTS}/figures/{{name}}.pdf",
        png=f"{RESULTS}/figures/{{name}}.png",
        table=f"{RESULTS}/figures/{{name}}.md",
    wildcard_constraints:
        name="|".join(RUN_FIGURES),
    params:
        scale=SCALE,
    resources:
        **job_resources("figures"),
    log:
        f"{RESULTS}/logs/figures/{{name}}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench plot-runs {wildcards.name} --runs {input} --out {output.pdf} --scale {params.scale} > {log} 2>&1"


rule runs_figure_reproduction:
    input:
        reproduction_runs_metrics,
    output:
        pdf="figures/{name}.pdf",
        png="figures/{name}.png",
        table="figures/{name}.md",
    wildcard_constraints:
        name="|".join(RUN_FIGURES),
    params:
        scale=REPRO,
        panels=reproduction_runs_panels,
    resources:
        **job_resources("figures"),
    log:
        f"results/{REPRO}/logs/figures/{{name}}_reproduction.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench plot-runs {wildcards.name} --runs {input} --out {output.pdf} --scale {params.scale} "
        "{params.panels} > {log} 2>&1"


rule headline:
    input:
        runs_figure_metrics,
    output:
        table=f"{RESULTS}/figures/{{name}}.csv",
        page=f"{RESULTS}/figures/{{name}}.md",
    wildcard_constraints:
        name="|".join(RUN_TABLES),
    params:
        scale=SCALE,
    resources:
        **job_resources("figures"),
    log:
        f"{RESULTS}/logs/figures/{{name}}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench headline --runs {input} --out {output.table} --scale {params.scale} > {log} 2>&1"


rule headline_reproduction:
    input:
        reproduction_runs_metrics,
    output:
        table="figures/{name}.csv",
        page="figures/{name}.md",
    wildcard_constraints:
        name="|".join(RUN_TABLES),
    params:
        scale=REPRO,
    resources:
        **job_resources("figures"),
    log:
        f"results/{REPRO}/logs/figures/{{name}}_reproduction.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench headline --runs {input} --out {output.table} --scale {params.scale} > {log} 2>&1"

