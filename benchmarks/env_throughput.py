"""Env steps per second through the wrapper against bare robosuite, and reset time.

    python benchmarks/env_throughput.py [--steps 1000] [--tasks lift can square] [--out results/benchmarks/env.json]

Three ways of stepping the same task with the same random actions, timed in
alternating blocks in one process so that drift in machine load hits all three:

- ``robosuite``: bare ``robosuite.make`` with robosuite's default observables;
- ``robosuite_lowdim``: the same, with the observables the wrapper does not read
  switched off (what the wrapper does internally), which isolates the cost of
  the wrapper itself;
- ``wrapper``: :class:`steerbench.envs.tasks.ManipulationEnv` (Gymnasium API,
  flattening, success check, horizon).

Resets: the wrapper's soft reset against robosuite's hard reset (a new MuJoCo
model per episode).  The target is a wrapper overhead of at most 5 % over
``robosuite_lowdim``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from steerbench.envs.tasks import EnvConfig, ManipulationEnv, make_robosuite
from steerbench.provenance import provenance


def time_steps(step, actions: np.ndarray) -> float:
    start = time.perf_counter()
    for action in actions:
        step(action)
    return time.perf_counter() - start


def bench_task(task: str, steps: int, blocks: int, resets: int) -> dict:
    config = EnvConfig(task=task)
    wrapper = ManipulationEnv(config)
    bare = make_robosuite(config)
    bare_lowdim = make_robosuite(config)
    # switch off exactly what the wrapper switches off
    for name, observable in bare_lowdim._observables.items():
        if not wrapper.sim_env._observables[name].is_enabled():
            bare_lowdim.modify_observable(name, "enabled", False)
            bare_lowdim.modify_observable(name, "active", False)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps // blocks, 7))

    def wrapper_step(action):
        _, _, terminated, truncated, _ = wrapper.step(action)
        if terminated or truncated:
            wrapper.reset()

    def bare_stepper(env):
        # Same episodes as the wrapper: soft reset at the same horizon, so all
        # three variants simulate the same states (contacts cost time).
        counter = {"t": 0}

        def step(action):
            env.step(action)
            counter["t"] += 1
            if counter["t"] >= wrapper.horizon:
                env.reset()
                counter["t"] = 0

        return step

    variants = (("robosuite", bare_stepper(bare)), ("robosuite_lowdim", bare_stepper(bare_lowdim)), ("wrapper", wrapper_step))
    seconds = {"robosuite": 0.0, "robosuite_lowdim": 0.0, "wrapper": 0.0}
    wrapper.reset(seed=0)
    bare.reset()
    bare_lowdim.reset()
    for name, fn in variants:
        time_steps(fn, actions[:20])  # warm-up (numba compiles robosuite's kernels on first use)
    for block in range(blocks):
        for name, fn in variants:
            seconds[name] += time_steps(fn, actions)
    total = blocks * len(actions)
    rates = {name: total / s for name, s in seconds.items()}

    start = time.perf_counter()
    for i in range(resets):
        wrapper.reset(seed=i)
    soft_reset_ms = (time.perf_counter() - start) / resets * 1000
    hard = make_robosuite(config)
    hard.hard_reset = True
    hard.reset()
    start = time.perf_counter()
    for _ in range(max(3, resets // 10)):
        hard.reset()
    hard_reset_ms = (time.perf_counter() - start) / max(3, resets // 10) * 1000
    for env in (wrapper, bare, bare_lowdim, hard):
        env.close()
    return {
        "task": task,
        "steps": total,
        "steps_per_s": rates,
        "wrapper_overhead_vs_robosuite_lowdim": seconds["wrapper"] / seconds["robosuite_lowdim"] - 1.0,
        "wrapper_speedup_vs_robosuite_default": rates["wrapper"] / rates["robosuite"],
        "soft_reset_ms": soft_reset_ms,
        "hard_reset_ms": hard_reset_ms,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=["lift", "can", "square"])
    parser.add_argument("--steps", type=int, default=1500, help="steps per variant per task")
    parser.add_argument("--blocks", type=int, default=5)
    parser.add_argument("--resets", type=int, default=50)
    parser.add_argument("--out", default=None, help="write the results as JSON here")
    args = parser.parse_args()
    results = []
    for task in args.tasks:
        result = bench_task(task, args.steps, args.blocks, args.resets)
        results.append(result)
        rates = result["steps_per_s"]
        print(
            f"{task:7s} steps/s: robosuite {rates['robosuite']:7.1f}  robosuite(low-dim obs) "
            f"{rates['robosuite_lowdim']:7.1f}  wrapper {rates['wrapper']:7.1f}  "
            f"overhead {result['wrapper_overhead_vs_robosuite_lowdim']:+.1%}  "
            f"reset: soft {result['soft_reset_ms']:.1f} ms, hard {result['hard_reset_ms']:.0f} ms",
            flush=True,
        )
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({"results": results, **provenance()}, indent=2) + "\n")


if __name__ == "__main__":
    main()
