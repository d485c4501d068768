"""What several jobs share: the expert bundle of a task, where a demo file came from, a data caption."""

from __future__ import annotations

import json

from ..config import ConfigError


def load_bundle(expert_dir: str, task: str):
    """The expert bundle in ``expert_dir``, refused if it is another task's."""
    from ..experts.bundle import ExpertBundle

    bundle = ExpertBundle.load(expert_dir)
    if bundle.task != task:
        raise ConfigError(f"--expert-dir {expert_dir} is a {bundle.task!r} expert but --task is {task!r}")
    return bundle


def demo_provenance(path: str) -> dict:
    """Where the demos came from: the file, its episode count and the record the demos rule wrote."""
    import h5py

    with h5py.File(path, "r") as handle:
        env_args = json.loads(handle["data"].attrs["env_args"])
        return {"file": str(path), "episodes": len(handle["data"].keys()), "steerbench": env_args.get("steerbench")}


def data_caption(tables: dict, scale: str) -> str:
    """Scale, data source and experts of signals tables (task -> DataFrame), for a table's caption."""
    import pandas as pd

    from ..plots.human_analyses import experts_note, provenance

    signals = pd.concat(tables.values(), ignore_index=True)
    return f"scale: {scale}; data: {provenance(signals)}; experts: {experts_note(signals)}"
