"""benchmarks/run_grid.py's blocks: which runs a block names, and refusals of malformed blocks."""

import json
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


def test_the_queue_runs_at_most_workers_at_once_ships_each_success_and_returns_the_failures(tmp_path):
    from run_grid import run_queue

    # each fake run records its start and end, and writes its target unless it is the one that fails; the
    # first waits (up to 20 s) for the second to start, so it fails unless two run at once
    script = ("import sys, time, pathlib; target = pathlib.Path(sys.argv[1]); log = pathlib.Path('log.txt');"
              "log.open('a').write(f'start {target}\\n');"
              "deadline = time.time() + 20\n"
              "while '/a/' in str(target) and 'runs/bad' not in log.read_text() and time.time() < deadline:"
              " time.sleep(0.01)\n"
              "sys.exit(3) if '/a/' in str(target) and 'runs/bad' not in log.read_text() else None;"
              "target.parent.mkdir(parents=True, exist_ok=True);"
              "target.write_text('') if 'bad' not in str(target) else None;"
              "log.open('a').write(f'end {target}\\n')")
    queue = [f"runs/{name}/metrics.csv" for name in ("a", "bad", "c", "d", "e")]
    shipped, launched = [], []
    failed = run_queue(queue, tmp_path, 2,
                       command=lambda target: launched.append(target) or [sys.executable, "-c", script, target],
                       ship=lambda: shipped.append(sorted(p.parent.name for p in tmp_path.glob("runs/*/metrics.csv"))),
                       poll_s=0.05)
    assert failed == ["runs/bad/metrics.csv"]
    assert len(shipped) == 4 and shipped[-1] == ["a", "c", "d", "e"]  # shipped after every success, not at the end
    events, running, most = (tmp_path / "log.txt").read_text().split("\n"), 0, 0
    for event in filter(None, events):
        running += 1 if event.startswith("start") else -1
        most = max(most, running)
    assert most <= 2  # never more than the workers ('a' only succeeds if 'bad' ran beside it)
    assert launched == queue  # in queue order


def test_a_run_shipped_meanwhile_by_another_driver_is_not_started(tmp_path):
    from run_grid import run_queue

    queue = [f"runs/{name}/metrics.csv" for name in ("a", "b", "c")]
    launched, asked = [], []
    script = "import sys, pathlib; t = pathlib.Path(sys.argv[1]); t.parent.mkdir(parents=True); t.write_text('')"
    failed = run_queue(queue, tmp_path, 1, command=lambda target: launched.append(target) or [sys.executable, "-c",
                                                                                              script, target],
                       ship=lambda: None, poll_s=0.05,
                       skip=lambda target: asked.append(target) or target == "runs/b/metrics.csv")
    assert failed == [] and asked == queue  # asked as each is about to start
    assert launched == ["runs/a/metrics.csv", "runs/c/metrics.csv"]


def test_the_queue_keeps_block_order_drops_complete_runs_and_puts_killed_runs_first_in_their_block(tmp_path):
    from run_grid import build_queue

    resolved = resolve_scale(yaml.safe_load((ROOT / "config.yaml").read_text()), "lite")
    lift = block_targets(resolved, "lite", "lift", [0], ["stagnation"])
    can = block_targets(resolved, "lite", "can", [0], ["stagnation"])
    complete, killed = tmp_path / lift[0], tmp_path / lift[3]
    complete.parent.mkdir(parents=True), killed.parent.mkdir(parents=True)
    complete.write_text(""), killed.with_name("state.pkl").write_text("")
    queue = build_queue(resolved, "lite", ["lift:0:stagnation", "can:0:stagnation", "lift:0"], tmp_path)
    assert queue[0] == lift[3]  # resumes first
    assert lift[0] not in queue and len(queue) == len(lift) - 1 + len(can) + (
        len(block_targets(resolved, "lite", "lift", [0])) - len(lift))  # the third block adds only the other humans
    assert queue[len(lift) - 1:len(lift) - 1 + len(can)] == can
    with pytest.raises(SystemExit, match="'hopper' is not a task"):
        build_queue(resolved, "lite", ["hopper:0"], tmp_path)


def test_a_run_already_shipped_is_not_queued_again_from_a_new_worktree(tmp_path):
    from run_grid import build_queue

    resolved = resolve_scale(yaml.safe_load((ROOT / "config.yaml").read_text()), "lite")
    lift = block_targets(resolved, "lite", "lift", [0], ["stagnation"])
    shipped, workdir = tmp_path / "shipped", tmp_path / "worktree"
    for target, files in ((lift[0], ("metrics.csv", "run.json")), (lift[1], ("metrics.csv",))):
        run = shipped / Path(target).parent.relative_to("results/lite/runs")
        run.mkdir(parents=True)
        for name in files:
            (run / name).write_text("")
    queue = build_queue(resolved, "lite", ["lift:0:stagnation"], workdir, shipped)
    assert lift[0] not in queue  # shipped whole
    assert lift[1] in queue  # a metrics.csv without its run.json is not a shipped run
    assert len(queue) == len(lift) - 1
    assert len(build_queue(resolved, "lite", ["lift:0:stagnation"], workdir)) == len(lift)  # no --ship-to given


def test_the_time_left_is_the_mean_wall_time_per_task_and_algorithm_shared_by_the_workers(tmp_path):
    from run_grid import RunTimes

    def run_json(task, algorithm, seed, wall_s):
        path = tmp_path / "runs" / task / algorithm / "stagnation" / f"seed{seed}" / "run.json"
        path.parent.mkdir(parents=True)
        path.write_text(json.dumps({"wall_s": wall_s}))
        return path

    times = RunTimes([run_json("lift", "steer", 0, 1200), run_json("lift", "steer", 1, 2400),
                      run_json("lift", "hg_dagger", 0, 600)])
    target = "results/lite/runs/{}/{}/stagnation/seed3/metrics.csv".format
    assert times.estimate(target("lift", "steer")) == 30.0
    assert times.estimate(target("lift", "iwr")) == pytest.approx(70 / 3)  # none of its own: its task's mean
    assert times.estimate(target("can", "steer")) is None
    # 30 + 10 queued, STEER's 30 running for 20 of them: 50 min on 2 workers; Can's run not yet timed
    text = times.hours_left([target("lift", "steer"), target("lift", "hg_dagger"), target("can", "iwr")],
                            {target("lift", "steer").replace("seed3", "seed4"): 20.0}, workers=2)
    assert text == "about 0.4 h left at 2 side by side, besides 1 run(s) of a task not timed yet"


def test_stopping_a_call_stops_the_training_process_under_it(tmp_path):
    import os
    import time

    from run_grid import start, stop

    # like Snakemake on SIGTERM, the parent waits for its job; the job is what must stop
    script = "trap '' TERM; sleep 60 & echo $! > child.pid; wait"
    process = start(["bash", "-c", script], tmp_path)
    pid_file = tmp_path / "child.pid"
    for _ in range(200):
        if pid_file.is_file() and pid_file.read_text().strip():
            break
        time.sleep(0.02)
    child = int(pid_file.read_text())
    stop(process, grace_s=1.0)
    assert process.poll() is not None
    with pytest.raises(ProcessLookupError):
        for _ in range(100):  # the child is gone (reaped by init) within a moment
            os.kill(child, 0)
            time.sleep(0.02)
