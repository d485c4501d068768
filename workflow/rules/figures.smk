# The figures and tables.  results/<scale>/figures/ holds this run's;
# figures/ holds the reproduction at figures.scale (config.yaml), rendered from
# the tables that ship with the repository (shipped/<scale>/), so it takes
# seconds from a fresh clone.  A smoke run never writes figures/.  Table 1 and
# the candidates' table come out of fitting the gates (rule fit_humans at a
# scale; the rule below for the reproduction); every other target is drawn by
# the `figure` or `table` rule from its entry in the registry.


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


# One rule per kind renders any registered target (src/steerbench/plots/registry.py) into either root:
# "" (figures/, the reproduction) or results/<scale>/ (this scale's own results).
rule figure:
    input:
        target_inputs,
    output:
        pdf="{root}figures/{name}.pdf",
        png="{root}figures/{name}.png",
        page="{root}figures/{name}.md",
    wildcard_constraints:
        root=f"(results/{SCALE}/)?",
        name="|".join(drawn(FIGURES)),
    params:
        sources=target_arguments,
        scale=target_scale,
    resources:
        **job_resources("figures"),
    log:
        "{root}logs/figures/{name}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench figure {wildcards.name} {params.sources} --out {output.pdf} --scale {params.scale} > {log} 2>&1"


rule table:
    input:
        target_inputs,
    output:
        table="{root}figures/{name}.csv",
        page="{root}figures/{name}.md",
    wildcard_constraints:
        root=f"(results/{SCALE}/)?",
        name="|".join(drawn(TABLES)),
    params:
        sources=target_arguments,
        scale=target_scale,
    resources:
        **job_resources("figures"),
    log:
        "{root}logs/figures/{name}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench figure {wildcards.name} {params.sources} --out {output.table} --scale {params.scale} > {log} 2>&1"
