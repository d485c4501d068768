"""benchmarks/run_grid.py's blocks: which runs a block names, and refusals of malformed blocks."""

import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from run_grid import block_targets, parse_block  # noqa: E402

from steerbench.config import resolve_scale  # noqa: E402


def test_a_block_is_a_task_seeds_and_optionally_human_models():
    assert parse_block("lift:0-2") == ("lift", [0, 1, 2], [])
    assert parse_block("can:0,2") == ("can", [0, 2], [])
    assert parse_block("lift:3-4:panel,random") == ("lift", [3, 4], ["panel", "random"])
    for bad in ("lift", "lift:", "lift:a-b"):
        with pytest.raises(SystemExit, match="--block"):
            parse_block(bad)


def test_the_three_task_block_leaves_the_human_model_figures_runs_for_later():
    resolved = resolve_scale(yaml.safe_load((ROOT / "config.yaml").read_text()), "lite")
    everything = block_targets(resolved, "lite", "lift", [0, 1, 2])
    main = block_targets(resolved, "lite", "lift", [0, 1, 2], ["stagnation"])
    assert len(main) == 8 * 3 + 3  # the eight algorithms, and Fig. 18's HG-DAgger without the demos
    assert all("/stagnation/" in t for t in main) and len(everything) > len(main)
    assert "results/lite/runs/lift/steer/stagnation/seed0/metrics.csv" in main
