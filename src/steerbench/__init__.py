"""steerbench: benchmarking learning from human interventions (the STEER paper's artifact).

Layout: ``envs`` (robosuite tasks, scripted experts), ``data`` (robomimic HDF5
demos, replay), ``agents``, ``humans``, ``analysis``, ``plots``, and ``cli``.
"""

__version__ = "0.1.0"

# Gymnasium ids of the robosuite tasks, registered on ``import steerbench`` (so
# ``gym.make("steerbench:steerbench/Lift-v0")`` works too).  The entry point is a
# string: nothing of robosuite, MuJoCo or JAX is imported until an environment is made.
GYM_IDS = {"lift": "steerbench/Lift-v0", "can": "steerbench/Can-v0", "square": "steerbench/Square-v0"}


def _register_envs() -> None:
    import gymnasium as gym

    for task, gym_id in GYM_IDS.items():
        if gym_id not in gym.registry:
            # max_episode_steps stays None: the environment reports truncation at its own horizon.
            gym.register(id=gym_id, entry_point="steerbench.envs.tasks:ManipulationEnv", kwargs={"task": task})


_register_envs()
