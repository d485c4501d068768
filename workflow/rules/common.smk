# Shared helpers: the resolved scale, target lists and path helpers (wildcard
# constraints live in the Snakefile: the linter wants rules and functions apart).
import dataclasses
import glob
import json
import os
import sys

# The scale and per-task resolution is the library's, so the rules and the CLI
# can never disagree about a setting (steerbench.config).
from steerbench.config import demo_block_for_task, env_block_for_task, expert_block_for_task, resolve_scale
from steerbench.config import dataclass_from_mapping
from steerbench.humans.fitting import FitConfig
from steerbench.settings_check import check_every_job

ALL_TASKS = ("lift", "can", "square")
SCALE = config["scale"]
CFG = resolve_scale(config, SCALE)
# Every job's settings typed now, so a bad value stops the DAG before any job deletes its old outputs.
check_every_job(CFG, f"config (scale {SCALE})")
TASKS = CFG["tasks"]
RESULTS = f"results/{SCALE}"


def demo_files():
    return expand(f"{RESULTS}/demos/{{task}}.hdf5", task=TASKS)


def env_settings(task):
    return env_block_for_task(CFG, task)


def demo_settings(task):
    return demo_block_for_task(CFG, task)


def demo_job_json(wildcards):
    """The resolved settings `steerbench demos --settings` takes, as JSON."""
    return json.dumps({"env": env_settings(wildcards.task), "demos": demo_settings(wildcards.task)})


def user_demo_file(wildcards):
    """A user's own robomimic HDF5 for this task, when config names one."""
    path = demo_settings(wildcards.task)["file"]
    return [path] if path else []


def shipped_expert(task):
    """The repository's shipped expert for this task at this scale, if it has one and retraining is off."""
    folder = f"experts/{SCALE}/{task}"
    if CFG["retrain_experts"] or not os.path.isfile(f"{folder}/selected.json"):
        return None
    return folder


def expert_inputs(wildcards):
    shipped = shipped_expert(wildcards.task)
    if shipped:
        return {"shipped": f"{shipped}/selected.json"}
    return {"demos": f"{RESULTS}/demos/{wildcards.task}.hdf5"}


def expert_source_arguments(wildcards):
    shipped = shipped_expert(wildcards.task)
    if shipped:
        return f"--install-from {shipped}"
    return f"--demos {RESULTS}/demos/{wildcards.task}.hdf5"


def expert_job_json(wildcards):
    """The resolved settings `steerbench train-expert --settings` takes, as JSON."""
    return json.dumps({"env": env_settings(wildcards.task), "experts": expert_block_for_task(CFG, wildcards.task)})


def expert_files():
    return expand(f"{RESULTS}/experts/{{task}}/selected.json", task=TASKS) + [
        f"{RESULTS}/experts/learning_curves.png"
    ]


def expert_eval_arguments(wildcards):
    """TASK=path pairs for `steerbench plot-experts`."""
    return " ".join(f"{task}={RESULTS}/experts/{task}/eval.csv" for task in TASKS)


# -- humans: intervention data, signals, fitting -----------------------------------

HUMANS = CFG["humans"]
HUMAN_TASKS = HUMANS["tasks"] or TASKS
REPRO = config["figures"]["scale"]  # the scale of the reproduction under figures/


def resolved_config(scale):
    """The config at another scale (the reproduction's), resolved as CFG is."""
    return resolve_scale(config, scale)


def human_data_file(wildcards):
    """The intervention data one task's analyses read: the synthetic panel's log or the configured file."""
    if HUMANS["data"]["source"] == "panel":
        return f"{RESULTS}/humans/panel/{wildcards.task}.parquet"
    path = HUMANS["data"]["files"].get(wildcards.task)
    if not path:
        raise ValueError(
            f"config.yaml humans.data.files.{wildcards.task}: humans.data.source is 'file', "
            f"so a Parquet, CSV or HITL HDF5 file is required for {wildcards.task}"
        )
    return path


def human_participant_argument(wildcards):
    participant = HUMANS["data"]["participant"]
    return f"--participant {participant}" if participant and HUMANS["data"]["source"] == "file" else ""


def shipped_signals(scale, task):
    """The repository's signals table for this scale and task (shipped/<scale>/humans/signals/), if any."""
    path = f"shipped/{scale}/humans/signals/{task}.parquet"
    return path if os.path.isfile(path) else None


def signals_file(task):
    """One task's signals table at this scale: the shipped one (panel data on the shipped expert), else the DAG's."""
    shipped = shipped_signals(SCALE, task)
    # The shipped V* and Q* are the shipped expert's: a retrained expert needs its own.
    if shipped and shipped_expert(task) and HUMANS["data"]["source"] == "panel" and not HUMANS["recompute_data"]:
        return shipped
    return f"{RESULTS}/humans/signals/{task}.parquet"


def signals_files():
    return [signals_file(task) for task in HUMAN_TASKS]


def signals_arguments(wildcards=None):
    """TASK=path pairs for `steerbench fit-humans` and `steerbench figure`."""
    return " ".join(f"{task}={signals_file(task)}" for task in HUMAN_TASKS)


def reproduction_signals(wildcards=None):
    """The reproduction's signals tables: shipped at figures.scale, or this run's when that is the scale it runs."""
    reproduction = resolved_config(REPRO)
    tasks = reproduction["humans"]["tasks"] or reproduction["tasks"]
    paths = {}
    for task in tasks:
        shipped = shipped_signals(REPRO, task)
        if shipped:
            paths[task] = shipped
        elif REPRO == SCALE:
            paths[task] = signals_file(task)
        else:
            raise ValueError(
                f"figures/ is the {REPRO} reproduction, but shipped/{REPRO}/humans/signals/{task}.parquet is missing; "
                f"recompute it with: snakemake --cores 2 figures/table1.csv --config scale={REPRO}"
            )
    return paths


def reproduction_signal_files(wildcards=None):
    return list(reproduction_signals().values())


def reproduction_signal_arguments(wildcards=None):
    return " ".join(f"{task}={path}" for task, path in reproduction_signals().items())


def fit_settings_json(scale):
    # The fit's params are its typed config, so `gates: null` reads as the registry's gates (FitConfig): a new
    # gate module changes them, and Snakemake refits.
    return json.dumps(dataclasses.asdict(dataclass_from_mapping(FitConfig, resolved_config(scale)["humans"]["fit"],
                                                                "humans.fit")))


def human_figure_files():
    return [f"{RESULTS}/figures/table1.csv", f"{RESULTS}/figures/fig2.pdf", f"{RESULTS}/figures/fig4.pdf"]


def expert_dir_of(wildcards, input):
    """The expert folder of a rule whose input `expert` is its selected.json."""
    return os.path.dirname(input.expert)


# -- runs: algorithm x human model x task x seed ---------------------------------------

from steerbench.config import NAME, run_grid, run_settings_for  # NAME: a task, algorithm or human model name
from steerbench.runs.mixture import PERSON  # a real person live in a run: never in the grid
from steerbench.plots.registry import FIGURES, TABLES, TARGETS, runs_text  # the one list of figures and tables

RUNS = run_grid(CFG)


def run_dir(scale, run):
    return f"results/{scale}/runs/{run['task']}/{run['algorithm']}/{run['human']}/seed{run['seed']}"


def run_job_json(wildcards):
    """The resolved settings `steerbench run --settings` takes, as JSON."""
    return json.dumps(run_settings_for(CFG, wildcards.task, wildcards.algorithm))


def figure_runs(name, runs, people=()):
    """The grid's runs a target draws; ``people``: real people's run files, which count where it compares."""
    return TARGETS[name].drawn_runs(runs, [person_run(path) for path in people])


def person_run(path):
    """A real person's run file, .../<task>/<algorithm>/person/seed<n>/<file>, as a run dict."""
    task, algorithm, human, seed = path.split("/")[-5:-1]
    return {"task": task, "algorithm": algorithm, "human": human, "seed": int(seed.removeprefix("seed"))}


def run_files():
    return [f"{run_dir(SCALE, run)}/metrics.csv" for run in RUNS]


def shipped_run_file(run, file):
    return f"shipped/{run_dir(REPRO, run).removeprefix('results/')}/{file}"


def reproduction_runs(name, people=()):
    """(run files, runs still missing, all its runs) of a reproduction target: the shipped runs at
    figures.scale, or this DAG's own when it runs at that scale.  A target renders from the shipped subset and
    its caption lists the rest; with none shipped, the error says how to compute them."""
    runs, file = figure_runs(name, run_grid(resolved_config(REPRO)), people), TARGETS[name].run_file
    shipped = [os.path.isfile(shipped_run_file(r, file)) for r in runs]
    if REPRO == SCALE:
        return [shipped_run_file(r, file) if is_shipped else f"{run_dir(SCALE, r)}/{file}"
                for r, is_shipped in zip(runs, shipped)], [], runs
    paths = [shipped_run_file(r, file) for r, is_shipped in zip(runs, shipped) if is_shipped]
    if not paths:
        raise ValueError(
            f"figures/{name} is the {REPRO} reproduction, but none of its {len(runs)} runs' {file} is shipped under "
            f"shipped/{REPRO}/runs/ ({runs_text(runs, name_humans=True)}); recompute them with: snakemake --cores 2 "
            f"figures/{name}.pdf --config scale={REPRO}"
        )
    return paths, [r for r, is_shipped in zip(runs, shipped) if not is_shipped], runs


def people_runs(name, runs_root):
    """A reference target's runs with real people (human `person`) under runs_root: made live with
    `steerbench run --human person`, never by the DAG, so they are found on disk, not asked for."""
    spec = TARGETS[name]
    if not spec.shows_reference or spec.reads != "runs":
        return []
    found = []
    for algorithm in spec.algorithms:  # <runs_root>/<task>/<algorithm>/person/seed<n>/<file>
        found += [path for path in sorted(glob.glob(f"{runs_root}/*/{algorithm}/{PERSON}/seed*/{spec.run_file}"))
                  if not spec.tasks or path.split("/")[-5] in spec.tasks]
    return found


def target_sources(wildcards):
    """(input files, `steerbench figure` arguments) of a target under its root: figures/ is the reproduction
    (shipped tables at figures.scale), results/<scale>/figures/ this scale's own results."""
    spec, reproduction = TARGETS[wildcards.name], wildcards.root == ""
    if spec.reads == "signals":
        signals = reproduction_signals() if reproduction else {task: signals_file(task) for task in HUMAN_TASKS}
        return list(signals.values()), "--signals " + " ".join(f"{t}={p}" for t, p in signals.items())
    if reproduction:
        people = people_runs(wildcards.name, f"shipped/{REPRO}/runs")
        paths, missing, runs = reproduction_runs(wildcards.name, people)
    else:
        people = people_runs(wildcards.name, f"{RESULTS}/runs")
        runs = figure_runs(wildcards.name, RUNS, people)
        paths, missing = [f"{run_dir(SCALE, run)}/{TARGETS[wildcards.name].run_file}" for run in runs], []
    paths += people
    tasks = list(dict.fromkeys(r["task"] for r in runs))
    names = " ".join(f"{r['task']}/{r['algorithm']}/{r['human']}/seed{r['seed']}" for r in missing)
    # a reproduction task with no shipped expert has no runs to wait for: its panels say so
    no_expert = [t for t in tasks if reproduction and not os.path.isfile(f"experts/{REPRO}/{t}/selected.json")]
    return paths, (f"--runs {' '.join(paths)} --tasks {' '.join(tasks)}" + (f" --missing {names}" if names else "")
                   + (f" --no-expert {' '.join(no_expert)}" if no_expert else ""))


def target_inputs(wildcards):
    return target_sources(wildcards)[0]


def target_arguments(wildcards):
    return target_sources(wildcards)[1]


def target_scale(wildcards):
    return REPRO if wildcards.root == "" else SCALE


def drawn(names):
    """The registered targets the `figure` and `table` rules draw (not the fit's own tables)."""
    return [name for name in names if TARGETS[name].draw != "fit-humans"]


# -- the report ---------------------------------------------------------------------------

# `snakemake --report report.html` reports the DAG of the default target, and refuses any report() file in it
# that does not exist.  So while reporting, the default target asks only for the targets that exist (the shipped
# reproduction under figures/, there from a fresh clone, and this scale's figures once a run has made them).
REPORTING = "--report" in sys.argv
REPORT_CATEGORY = "Reproduction (figures/, from the shipped tables)"
SCALE_REPORT_CATEGORY = f"This scale's results (results/{SCALE}/figures/)"


def report_category(wildcards):
    return REPORT_CATEGORY if wildcards.root == "" else SCALE_REPORT_CATEGORY


def report_labels(file_kind):
    return {"target": "{name}", "file": file_kind}


def reproduction_target_files():
    """The reproduction's tables and figures under figures/, one file per registered target."""
    return [f"figures/{name}.{'pdf' if t.kind == 'figure' else 'csv'}" for name, t in TARGETS.items()]


def report_files():
    """What the default target asks for while reporting - every registered target's file that exists, both roots."""
    wanted = reproduction_target_files() + human_figure_files() + runs_figure_files()
    return [path for path in wanted if os.path.isfile(path)]


def runs_figure_files():
    """This scale's figures and tables of runs, where its grid has runs for them."""
    return [f"{RESULTS}/figures/{name}.{'pdf' if TARGETS[name].kind == 'figure' else 'csv'}"
            for name in drawn(TARGETS) if TARGETS[name].reads != "signals" and figure_runs(name, RUNS)]


def job_resource(rule_name, key):
    """A rule's cluster resource from config.yaml's `resources` block at this scale (per task where given so)."""
    value = CFG["resources"][rule_name][key]
    if isinstance(value, dict):
        return lambda wildcards: value[wildcards.task]
    return value


def job_resources(rule_name):
    """runtime (minutes), mem_mb and cpus_per_task (the job's threads) for a rule, as Snakemake's resources."""
    return {
        "runtime": job_resource(rule_name, "runtime"),
        "mem_mb": job_resource(rule_name, "mem_mb"),
        "cpus_per_task": lambda wildcards, threads: threads,
    }
