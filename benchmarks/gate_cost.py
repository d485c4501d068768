"""Cost of one simulated-human decision against one env step (the issue's bar: at most 10 %).

    python benchmarks/gate_cost.py [--expert-dir experts/lite/lift] [--steps 500] [--out results/benchmarks/gates.json]

In one process, on the same states, alternating blocks so that drift in the
machine's load hits both:

- ``env``: ``ManipulationEnv.step`` of the expert's task and action mode;
- ``<gate>``: ``SimulatedHuman.decide`` for every registered gate, outside a
  takeover, which is the per-step work a gate adds to the training loop:
  the jitted signals of the current state (V* with its Monte-Carlo samples
  for stagnation), the history window and the draw.  The corrective action
  of pi_h, paid only while the human is in control, is timed apart (``pi_h``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from steerbench.experts.bundle import ExpertBundle
from steerbench.envs.tasks import ManipulationEnv
from steerbench.humans.gates import GATES, make_gate
from steerbench.humans.simulated import SimulatedHuman
from steerbench.humans.takeover import SegmentLengths
from steerbench.provenance import provenance


def collect_states(env, steps: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    observations, actions = [], []
    for _ in range(steps):
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        observations.append(obs)
        actions.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset(seed=int(rng.integers(1 << 30)))
    return np.array(observations), np.array(actions)


def per_step_ms(fn, count: int) -> float:
    start = time.perf_counter()
    for i in range(count):
        fn(i)
    return 1000 * (time.perf_counter() - start) / count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--expert-dir", default="experts/lite/lift")
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--blocks", type=int, default=3)
    parser.add_argument("--out", default="results/benchmarks/gates.json")
    args = parser.parse_args()

    bundle = ExpertBundle.load(args.expert_dir)
    env = ManipulationEnv(bundle.env)
    observations, actions = collect_states(env, args.steps, seed=0)
    # Never fires (rate 0, delta below any progress...): we time the decision, not the takeover.
    quiet = {"stagnation": {"delta": -10.0}, "perfect_expert": {"delta": -10.0}, "q_value": {"threshold": 10.0},
             "action_diff": {"threshold": 10.0}, "random": {"rate": 0.0}, "boltzmann": {"cost": 10.0},
             "probit": {"c": 10.0}}
    humans = {name: SimulatedHuman(make_gate(name, quiet[name]), bundle, SegmentLengths((5,))) for name in sorted(GATES)}

    def env_step(i):
        if env.elapsed_steps == 0 or env._needs_reset:
            env.reset(seed=i)
        env.step(actions[i])

    def gate_step(human):
        def step(i):
            human.decide(observations[i], actions[i])
        return step

    timings: dict[str, list[float]] = {"env": [], "pi_h": [], **{name: [] for name in humans}}
    for human in humans.values():  # compile once outside the timed blocks
        human.reset(0)
        gate_step(human)(0)
    bundle.pi_h(observations[:1])
    for _ in range(args.blocks):
        env.reset(seed=1)
        timings["env"].append(per_step_ms(env_step, args.steps))
        for name, human in humans.items():
            human.reset(1)
            timings[name].append(per_step_ms(gate_step(human), args.steps))
        timings["pi_h"].append(per_step_ms(lambda i: bundle.pi_h(observations[i : i + 1]), args.steps))
    env_ms = float(np.median(timings["env"]))
    result = {
        "expert": args.expert_dir,
        "task": bundle.task,
        "action_mode": bundle.env.action_mode,
        "steps_per_block": args.steps,
        "blocks": args.blocks,
        "ms_per_step": {name: float(np.median(values)) for name, values in timings.items()},
        "ratio_to_env_step": {name: float(np.median(values)) / env_ms for name, values in timings.items() if name != "env"},
        **provenance(),
    }
    print(f"env step: {env_ms:.2f} ms")
    for name, ratio in sorted(result["ratio_to_env_step"].items(), key=lambda kv: -kv[1]):
        print(f"{name:>15}: {result['ms_per_step'][name]:.3f} ms  = {100 * ratio:.1f} % of an env step")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
