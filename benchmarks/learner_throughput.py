"""Critic updates per second of the fused SAC/RLPD update, against a roofline and the reference style.

    python benchmarks/learner_throughput.py [--obs-dim 19] [--action-dim 7] [--repeats 5] [--blocks 6]

At the paper's configuration (Table 4: 3 x 256 MLPs, batch 256, UTD 5, 10
critics) this times, in one process:

- ``fused``: :meth:`SACAgent.update`, all UTD critic steps in one ``lax.scan``;
- ``unrolled``: the same maths written the way the RLPD reference writes it,
  one minibatch per critic step in a Python loop inside ``jit`` (unrolled at
  trace time, so the compiled program holds UTD copies of the critic step),
  each step sampling its own next actions;

and reports each against a roofline: the update's FLOPs (XLA's own cost
analysis of the compiled program) divided by this machine's measured float32
matmul throughput.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from steerbench.agents.sac import SACAgent, SACConfig
from steerbench.provenance import provenance


def matmul_flops_per_s(size: int = 1024, repeats: int = 20) -> float:
    """Sustained float32 matmul throughput (the roofline's compute ceiling)."""
    a = jnp.ones((size, size), jnp.float32)
    matmul = jax.jit(lambda x, y: x @ y)
    matmul(a, a).block_until_ready()
    start = time.perf_counter()
    for _ in range(repeats):
        out = matmul(a, a)
    out.block_until_ready()
    return 2 * size**3 * repeats / (time.perf_counter() - start)


@jax.jit
def update_unrolled(agent: SACAgent, batch):
    """RLPD-reference style: a Python loop over the UTD minibatches, unrolled when traced.

    As in RLPD's ``SACLearner.update``, each critic step samples its own next
    actions; the critic step itself (subsampled target ensemble, loss, Adam,
    soft update) is the same code as the fused update's.
    """
    config = agent.config
    infos = []
    for k in range(config.utd_ratio):
        minibatch = jax.tree_util.tree_map(lambda x: x[k * config.batch_size : (k + 1) * config.batch_size], batch)
        rng, key = jax.random.split(agent.rng)
        next_actions, next_log_probs = agent.next_actions(key, minibatch["next_observations"])
        agent, info = agent.replace(rng=rng)._critic_step(minibatch, next_actions, next_log_probs)
        infos.append(info)
    agent, actor_info = agent._actor_step(minibatch)
    return agent, {**infos[-1], **actor_info}


def random_batch(rows: int, obs_dim: int, action_dim: int) -> dict:
    rng = np.random.default_rng(0)
    return {
        "observations": rng.normal(size=(rows, obs_dim)).astype(np.float32),
        "actions": rng.uniform(-1, 1, size=(rows, action_dim)).astype(np.float32),
        "rewards": rng.integers(0, 2, size=rows).astype(np.float32),
        "masks": np.ones(rows, np.float32),
        "next_observations": rng.normal(size=(rows, obs_dim)).astype(np.float32),
    }


def compile_and_warm(update, agent, batch) -> float:
    start = time.perf_counter()
    _, info = update(agent, batch)
    jax.block_until_ready(info)
    return time.perf_counter() - start


def time_calls(update, agent, batch, repeats: int) -> float:
    start = time.perf_counter()
    for _ in range(repeats):
        agent, info = update(agent, batch)
    jax.block_until_ready(info)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--obs-dim", type=int, default=19)  # Lift
    parser.add_argument("--action-dim", type=int, default=7)
    parser.add_argument("--repeats", type=int, default=5, help="calls per timed block")
    parser.add_argument("--blocks", type=int, default=6, help="alternating blocks per variant")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()

    config = SACConfig()  # the paper's values
    agent = SACAgent.create(0, args.obs_dim, args.action_dim, config)
    batch = jax.device_put(random_batch(config.utd_ratio * config.batch_size, args.obs_dim, args.action_dim))
    flops = jax.jit(SACAgent.update).lower(agent, batch).compile().cost_analysis()
    flops = (flops[0] if isinstance(flops, list) else flops)["flops"]
    peak = matmul_flops_per_s()

    variants = (("fused", SACAgent.update), ("unrolled", update_unrolled))
    compile_s = {name: compile_and_warm(update, agent, batch) for name, update in variants}
    # Alternate short blocks so that drift in machine load hits both variants alike.
    total = {name: 0.0 for name, _ in variants}
    for _ in range(args.blocks):
        for name, update in variants:
            total[name] += time_calls(update, agent, batch, args.repeats)
    results = {}
    for name, _ in variants:
        seconds = total[name] / (args.blocks * args.repeats)
        results[name] = {
            "compile_s": compile_s[name],
            "update_ms": seconds * 1000,
            "critic_updates_per_s": config.utd_ratio / seconds,
            "fraction_of_roofline": (flops / seconds) / peak,
        }
    roofline_updates_per_s = config.utd_ratio * peak / flops
    summary = {
        "config": {"hidden_dims": config.hidden_dims, "batch_size": config.batch_size,
                   "utd_ratio": config.utd_ratio, "num_qs": config.num_qs},
        "update_gflop": flops / 1e9,
        "matmul_gflop_per_s": peak / 1e9,
        "roofline_critic_updates_per_s": roofline_updates_per_s,
        "results": results,
        "fused_speedup_over_unrolled": results["unrolled"]["update_ms"] / results["fused"]["update_ms"],
        "fused_compile_speedup": results["unrolled"]["compile_s"] / results["fused"]["compile_s"],
        **provenance(),
    }
    print(f"update: {flops / 1e9:.2f} GFLOP; matmul peak here {peak / 1e9:.1f} GFLOP/s; "
          f"roofline {roofline_updates_per_s:.1f} critic updates/s")
    for name, row in results.items():
        print(f"{name:9s} {row['update_ms']:7.1f} ms/update  {row['critic_updates_per_s']:6.1f} critic updates/s  "
              f"{row['fraction_of_roofline']:.0%} of roofline  (compile {row['compile_s']:.1f} s)")
    print(f"fused / unrolled: {summary['fused_speedup_over_unrolled']:.2f}x per update, "
          f"{summary['fused_compile_speedup']:.2f}x faster to compile")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
