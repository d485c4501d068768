"""Can one actor do what several Square checkpoints do between them? (issue 16)

`benchmarks/square_failures.py` found that R10b's checkpoints fail on different
initial states: its 20.2k and 30.1k actors (74 % and 77 % on the test seeds) fail
together on one test episode of 100. This probe runs the expert's distillation
(`steerbench.experts.distill.distill`, the same code the expert rule runs with
`experts.distill`) on named checkpoints of an expert being trained, with the
settings given here, and plays the student on the evaluation seeds and on the
held-out test seeds, without touching the expert's folder.

    taskset -c 0 python benchmarks/square_distill.py --task square --teachers 30078,20183,50051 \\
        --dagger 0 --out distilled.msgpack

The environment, network, seeds and (unless given here) the distillation's settings come from
``config.yaml`` at ``--scale`` (lite: ``experts.distill``), as the expert rule resolves them;
run it from the worktree whose expert it reads.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

from steerbench.envs.tasks import ManipulationEnv  # noqa: E402
from steerbench.experts.bundle import CheckpointLoader  # noqa: E402
from steerbench.experts.distill import distill  # noqa: E402
from steerbench.runs.checkpoint import checkpoint_bytes  # noqa: E402
from steerbench.runs.evaluation import evaluate  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--teachers", required=True, help="checkpoint steps, comma-separated, in the order tried")
    parser.add_argument("--episodes", type=int, help="collection seeds (default: the config's)")
    parser.add_argument("--collect-seed", type=int, help="collection episode j resets with this + j (default: the config's)")
    parser.add_argument("--bc-steps", type=int, help="the student's first fit (default: the config's)")
    parser.add_argument("--dagger", type=int, help="DAgger rounds after the first fit (default: the config's)")
    parser.add_argument("--dagger-bc-steps", type=int, help="the fit after each round (default: the config's)")
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--test-episodes", type=int, default=100)
    parser.add_argument("--out", help="where to write the student's checkpoint")
    args = parser.parse_args()
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    steps = [int(s) for s in args.teachers.split(",")]
    given = {"episodes": args.episodes, "seed": args.collect_seed, "bc_steps": args.bc_steps,
             "dagger_rounds": args.dagger, "dagger_bc_steps": args.dagger_bc_steps}
    settings = dataclasses.replace(loader.experts.distill, teachers=len(steps),
                                   **{k: v for k, v in given.items() if v is not None})
    config = dataclasses.replace(loader.experts, distill=settings)
    env = ManipulationEnv(loader.env)
    teachers = {s: loader(f"checkpoints/step_{s}.msgpack") for s in steps}
    template = loader.fresh_agent(config.seed)  # the student starts where the rule's would
    student, record = distill(teachers, template, env, config, log=lambda line: print(line, flush=True))
    if args.out:
        Path(args.out).write_bytes(checkpoint_bytes(student))
    start = time.perf_counter()
    record["eval_success"] = evaluate(student, env, args.eval_episodes, config.eval_seed)["success_rate"]
    record["test_success"] = evaluate(student, env, args.test_episodes, config.test_seed)["success_rate"]
    record["evaluate_s"] = round(time.perf_counter() - start)
    print(json.dumps({"task": args.task, **record}), flush=True)


if __name__ == "__main__":
    main()
