# The figures and tables.  results/<scale>/figures/ holds this run's;
# figures/ holds the reproduction at figures.scale (config.yaml), rendered from
# the tables that ship with the repository (shipped/<scale>/), so it takes
# seconds from a fresh clone.  A smoke run never writes figures/; re-render it
# after shipping runs with `snakemake -f figures/<name>.pdf`.  Every output
# marked report() goes into `snakemake --report report.html` (figures/ from a
# fresh clone, and this scale's figures once made: see REPORTING).  Table 1 and
# the candidates' table come out of fitting the gates (rule fit_humans at a
# scale; the rule below for the reproduction); every other target is drawn by
# the `figure` or `table` rule from its entry in the registry.


rule table1_reproduction:
    input:
        reproduction_signal_files,
    output:
        table=report("figures/table1.csv", caption="../report/target.rst", category=REPORT_CATEGORY,
                     labels={"target": "table1", "file": "table"}),
        markdown=report("figures/table1.md", caption="../report/target.rst", category=REPORT_CATEGORY,
                        labels={"target": "table1", "file": "caption and numbers"}),
        candidates=report("figures/human_candidates.csv", caption="../report/target.rst", category=REPORT_CATEGORY,
                          labels={"target": "human_candidates", "file": "table"}),
        candidates_markdown=report("figures/human_candidates.md", caption="../report/target.rst",
                                   category=REPORT_CATEGORY, labels={"target": "human_candidates", "file": "caption and numbers"}),
    params:
        signals=reproduction_signal_arguments,
        settings=fit_settings_json(REPRO),
        scale=REPRO,
        title="Table 1 and the stagnation candidates",
        shows=f"{TARGETS['table1'].shows}; and {TARGETS['human_candidates'].shows}",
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
        png=report("{root}figures/{name}.png", caption="../report/target.rst", category=report_category,
                   labels=report_labels("figure")),
        page=report("{root}figures/{name}.md", caption="../report/target.rst", category=report_category,
                    labels=report_labels("caption and numbers")),
    wildcard_constraints:
        root=f"(results/{SCALE}/)?",
        name="|".join(drawn(FIGURES)),
    params:
        sources=target_arguments,
        scale=target_scale,
        title=lambda wildcards: TARGETS[wildcards.name].title,
        shows=lambda wildcards: TARGETS[wildcards.name].shows,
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
        table=report("{root}figures/{name}.csv", caption="../report/target.rst", category=report_category,
                     labels=report_labels("table")),
        page=report("{root}figures/{name}.md", caption="../report/target.rst", category=report_category,
                    labels=report_labels("caption and numbers")),
    wildcard_constraints:
        root=f"(results/{SCALE}/)?",
        name="|".join(drawn(TABLES)),
    params:
        sources=target_arguments,
        scale=target_scale,
        title=lambda wildcards: TARGETS[wildcards.name].title,
        shows=lambda wildcards: TARGETS[wildcards.name].shows,
    resources:
        **job_resources("figures"),
    log:
        "{root}logs/figures/{name}.log",
    conda:
        "../envs/steerbench.yaml"
    shell:
        "steerbench figure {wildcards.name} {params.sources} --out {output.table} --scale {params.scale} > {log} 2>&1"
