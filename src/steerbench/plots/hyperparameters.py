"""Table 4: the hyper-parameters the runs actually used, beside the paper's Table 4.

Every value comes from the runs' own ``run.json`` (the resolved settings each
run was started with, and the human model's parameters it used), never from
``config.yaml``, so the table cannot drift from the numbers it describes.
First the paper's Table 4, row by row, with the value the runs used per task;
then every other setting the runs recorded (the run protocol, the RL and BC
cores, each algorithm's own block, the environment, the human model and the
experts), so nothing that shaped a number is hidden.  Where runs of one task
disagree (a setting changed between runs), the cell lists each value with its
run count.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from ..errors import InputError
from ..fileio import atomic_write_text
from .common import markdown_page
from .paper_table4 import PAPER_TABLE4
from .run_curves import TASK_ORDER, algorithm_labels, run_file_pattern

RUN_RECORD_PATH = run_file_pattern("run.json")


# The other recorded settings, section by section: (section, prefix in run.json, per algorithm?)
OTHER_SECTIONS = (
    ("run protocol", "settings.runs", False),
    ("environment", "settings.env", False),
    ("human model", "human_model", False),
    ("experts", "experts", False),
)
# in their own sections, or paths and names rather than settings
SKIPPED = ("settings.runs.sac", "settings.runs.bc", "settings.env.task", "experts.dir", "human_model.fitted")
CORES = (("core RL (all SAC-based learners)", "settings.runs.sac"), ("BC learner (HG-DAgger, IWR, SIRIUS)", "settings.runs.bc"))


def read_run_records(paths) -> list[dict]:
    """Each run's run.json, with its task, algorithm, human and seed from its path."""
    records = []
    for path in paths:
        match = RUN_RECORD_PATH.search(Path(path).as_posix())
        if not match:
            raise InputError(f"{path}: not a run's run.json (expected .../runs/<task>/<algorithm>/<human>/seed<n>/run.json)")
        try:
            record = json.loads(Path(path).read_text())
        except (OSError, json.JSONDecodeError) as error:
            raise InputError(f"{path}: cannot read the run's record ({error})") from None
        if "settings" not in record:
            raise InputError(f"{path}: no 'settings' (the resolved settings the run used); is it a run's run.json?")
        records.append({"path": str(path), **match.groupdict(), "seed": int(match["seed"]), "record": record})
    if not records:
        raise InputError("no runs' run.json given")
    return records


def leaves(tree, prefix: str) -> dict[str, object]:
    """Dotted path -> value of every leaf under a nested dict (lists are leaves)."""
    if not isinstance(tree, dict):
        return {prefix: tree}
    out = {}
    for key, value in tree.items():
        out.update(leaves(value, f"{prefix}.{key}"))
    return out


def lookup(record: dict, key: str):
    value = record
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def shown_value(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        if len(value) > 1 and len(set(map(str, value))) == 1:
            return f"{len(value)} x {shown_value(value[0])}"
        return "[" + ", ".join(shown_value(v) for v in value) + "]"
    return str(value)


def cell(values: list) -> tuple[str, int]:
    """The shown value of one task's runs: one value, or each with its run count where they disagree."""
    shown = pd.Series([shown_value(v) for v in values]).value_counts(sort=False)
    if len(shown) == 1:
        return shown.index[0], int(shown.iloc[0])
    return " / ".join(f"{v} ({n} runs)" for v, n in shown.items()), int(shown.sum())


def table4(records: list[dict]) -> pd.DataFrame:
    """Tidy: one row per (section, parameter, task) with the value the runs used and the paper's, where it has one."""
    tasks = [t for t in TASK_ORDER if any(r["task"] == t for r in records)]
    tasks += sorted({r["task"] for r in records} - set(tasks))
    labels = algorithm_labels()
    rows = []

    def add(section, parameter, key, paper, runs):
        for task in tasks:
            values = [lookup(r["record"], key) for r in runs if r["task"] == task]
            values = [v for v in values if v is not None]
            if values:
                value, count = cell(values)
                rows.append({"section": section, "parameter": parameter, "key": key, "paper": paper, "task": task,
                             "value": value, "runs": count})

    for row in PAPER_TABLE4:
        runs = [r for r in records if row.algorithm is None or r["algorithm"] == row.algorithm]
        add(row.section, row.parameter, row.key, row.paper, runs)
    for task in tasks:
        task_runs = [r for r in records if r["task"] == task]
        seeds = [len({r["seed"] for r in task_runs if r["algorithm"] == a}) for a in {r["algorithm"] for r in task_runs}]
        rows.append({"section": "budget", "parameter": "seeds per algorithm", "key": "seed", "paper": "3", "task": task,
                     "value": f"{min(seeds)}" if min(seeds) == max(seeds) else f"{min(seeds)}-{max(seeds)}",
                     "runs": len(task_runs)})
    covered = {row.key for row in PAPER_TABLE4}
    for section, prefix in CORES:
        for key in sorted(set().union(*(leaves(lookup(r["record"], prefix) or {}, prefix) for r in records)) - covered):
            add(section, key.removeprefix(prefix + "."), key, "", records)
    for algorithm in sorted({r["algorithm"] for r in records}, key=lambda a: (labels.get(a, a))):
        runs = [r for r in records if r["algorithm"] == algorithm]
        for key in sorted(set().union(*(leaves(r["record"]["settings"].get("algorithm") or {}, "settings.algorithm")
                                        for r in runs)) - {row.key for row in PAPER_TABLE4 if row.algorithm == algorithm}):
            add(labels.get(algorithm, algorithm), key.removeprefix("settings.algorithm."), key, "", runs)
    for section, prefix, _ in OTHER_SECTIONS:
        keys = set().union(*(leaves(lookup(r["record"], prefix) or {}, prefix) for r in records))
        for key in sorted(k for k in keys - covered if not k.startswith(SKIPPED)):
            add(section, key.removeprefix(prefix + "."), key, "", records)
    return pd.DataFrame(rows, columns=["section", "parameter", "key", "paper", "task", "value", "runs"])


def render_table4(target, sources, out_stem: Path, scale: str) -> list[Path]:
    records = [r for r in read_run_records(sources.runs) if target.draws_run(r)]
    if not records:
        raise InputError(f"{target.name}: none of the runs given is of {list(target.algorithms)} under "
                         f"{target.human or list(target.humans)}")
    table = table4(records)
    csv = out_stem.with_suffix(".csv")
    atomic_write_text(csv, table.assign(scale=scale).to_csv(index=False))
    wide = table.pivot_table(index=["section", "parameter", "paper"], columns="task", values="value", aggfunc="first",
                             sort=False).reset_index()
    tasks = [c for c in wide.columns if c not in ("section", "parameter", "paper")]
    lines = ["| section | parameter | paper (Table 4) | " + " | ".join(tasks) + " |", "|---|---|---|" + "---|" * len(tasks)]
    for row in wide.itertuples(index=False):
        cells = ["" if pd.isna(v) else str(v).replace("|", "/") for v in row[3:]]
        lines.append(f"| {row.section} | {row.parameter} | {row.paper} | " + " | ".join(cells) + " |")
    algorithms = sorted({r["algorithm"] for r in records})
    revisions = sorted({str(r["record"].get("git_revision", "unknown"))[:7] for r in records})
    caption = (f"scale: {scale}; read from the run.json of {len(records)} runs ({', '.join(algorithms)}; human model "
               f"{target.human}), git revision(s) {', '.join(revisions)}. The paper column is its Table 4, blank where "
               f"the paper states no value; the intervention model's row is the gate the runs used ({fit_data(records)}).")
    markdown_page(out_stem, target.title, lines, caption)
    return [csv, out_stem.with_suffix(".md")]


def fit_data(records: list[dict]) -> str:
    """What the runs' gates were fitted to, as their run.json recorded it (``human_model.fit_data``)."""
    sources = sorted({str((r["record"].get("human_model") or {}).get("fit_data") or "") for r in records})
    named = [source for source in sources if source]
    unrecorded = ("runs recorded before run.json named it: fitted to the scale's humans.data, the synthetic panel "
                  "unless humans.data.source is file") if "" in sources else ""
    said = f"fitted to: {', '.join(named)}" if named else ""
    return "; ".join(filter(None, [said, unrecorded]))
