"""Where do a Square expert's failing episodes stop? (issue 16)

Plays one checkpoint of a Square expert (``<expert-dir>/checkpoints/step_<n>.msgpack``)
deterministically on seeded episodes and sorts each episode by the furthest stage of
the task it reached, read from the simulator, not from the reward:

1. ``no grasp``: the gripper never held the nut;
2. ``grasped, not lifted``: held it, never raised it 5 cm above the table;
3. ``lifted, not over the peg``: never brought its centre within 3 cm of the peg in x and y;
4. ``over the peg, not down``: was over the peg but never lowered it onto the peg's
   base (robosuite's ``on_peg``: within 3 cm in x and y, less than 5 cm above the table);
5. ``on the peg, no success``: the nut sat on the peg's base at some step and the episode
   still did not succeed: the gripper stayed within about 4.2 cm of the nut, which
   robosuite's success check refuses (it needs ``1 - tanh(10 d) < 0.6``), or the nut left
   the peg again;
6. ``success``.

An expert whose failures are mostly in stage 5 needs to learn to let go, one whose failures
are in stage 1 needs to learn to reach and grasp: they call for different fixes.

    taskset -c 0 python benchmarks/square_failures.py --task square --step 30078 --episodes 50 --out failures.csv

The episodes default to the experts' evaluation seeds (100000 + j): an analysis that shapes
the recipe should not look at the held-out test seeds (200000 + j), which only measure it.

``--out`` writes one row per episode (seed, stage, steps, the nut's initial yaw and position), to see
whether the failures share a starting pose.

The environment and network come from ``config.yaml`` at ``--scale`` (lite), as the expert
rule resolves them; run it from the worktree whose expert it reads.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from steerbench.envs.tasks import ManipulationEnv  # noqa: E402
from steerbench.experts.bundle import CheckpointLoader  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402

STAGES = ("no grasp", "grasped, not lifted", "lifted, not over the peg", "over the peg, not down",
          "on the peg, no success", "success")
LIFT_M = 0.05  # height above the table that counts as lifted
OVER_PEG_M = 0.03  # robosuite's on_peg tolerance in x and y


def stage_reached(sim_env, stage: int) -> int:
    """The furthest stage index reached so far, given the current simulator state."""
    nut = sim_env.nuts[0]
    nut_pos = np.array(sim_env.sim.data.body_xpos[sim_env.obj_body_id[nut.name]])
    peg_pos = np.array(sim_env.sim.data.body_xpos[sim_env.peg1_body_id])
    table_z = sim_env.table_offset[2]
    grasped = sim_env._check_grasp(gripper=sim_env.robots[0].gripper, object_geoms=nut.contact_geoms)
    over_peg = bool(np.all(np.abs(nut_pos[:2] - peg_pos[:2]) < OVER_PEG_M))
    if grasped:
        stage = max(stage, 1)
    if grasped and nut_pos[2] > table_z + LIFT_M:
        stage = max(stage, 2)
    if stage >= 2 and over_peg:
        stage = max(stage, 3)
    if sim_env.on_peg(nut_pos, 0):
        stage = max(stage, 4)
    return stage


def nut_pose(sim_env) -> dict:
    """The nut's yaw about the vertical (degrees) and its x, y position (metres)."""
    body = sim_env.obj_body_id[sim_env.nuts[0].name]
    w, x, y, z = sim_env.sim.data.body_xquat[body]
    yaw = np.degrees(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    nut_x, nut_y = sim_env.sim.data.body_xpos[body][:2]
    return {"nut_yaw_deg": round(float(yaw), 1), "nut_x": round(float(nut_x), 4), "nut_y": round(float(nut_y), 4)}


def play(env, agent, episodes: int, seed: int) -> list[dict]:
    rows = []
    for j in range(episodes):
        obs, _ = env.reset(seed=seed + j)
        start_pose = nut_pose(env.sim_env)
        stage, steps = 0, 0
        while True:
            obs, _, terminated, truncated, info = env.step(np.asarray(agent.eval_actions(obs[None]))[0])
            steps += 1
            stage = stage_reached(env.sim_env, stage)
            if terminated or truncated:
                break
        if info["success"]:
            stage = len(STAGES) - 1
        rows.append({"seed": seed + j, "stage": STAGES[stage], "steps": steps, **start_pose})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--step", type=int, required=True, help="the checkpoint's env step")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--seed", type=int, default=100000,
                        help="episode j resets with seed + j (default: the experts' evaluation seeds)")
    parser.add_argument("--out", help="a CSV with one row per episode")
    args = parser.parse_args()
    if args.task != "square":
        parser.error(f"--task {args.task!r}: the stages are Square's (nut, peg); expected --task square")
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    agent = loader(f"checkpoints/step_{args.step}.msgpack")
    env = ManipulationEnv(loader.env)
    start = time.perf_counter()
    rows = play(env, agent, args.episodes, args.seed)
    counts = collections.Counter(r["stage"] for r in rows)
    print(json.dumps({"task": args.task, "step": args.step, "episodes": args.episodes, "first_seed": args.seed,
                      "stages": {s: counts.get(s, 0) for s in STAGES},
                      "mean_steps_by_stage": {s: round(float(np.mean([r["steps"] for r in rows if r["stage"] == s])), 1)
                                              for s in STAGES if counts.get(s)},
                      "wall_s": round(time.perf_counter() - start, 1)}), flush=True)
    if args.out:
        pd.DataFrame(rows).to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
