"""robosuite tasks behind the Gymnasium API, and scripted experts.

Importing this package registers the tasks with Gymnasium::

    import gymnasium as gym, steerbench.envs
    env = gym.make("steerbench/Lift-v0", action_mode="position")
"""

import gymnasium as gym

from .tasks import ACTION_DIMS, OBS_KEYS, TASKS, EnvConfig, ManipulationEnv, flatten_obs, make_env

GYM_IDS = {"lift": "steerbench/Lift-v0", "can": "steerbench/Can-v0", "square": "steerbench/Square-v0"}


def _register() -> None:
    for task, gym_id in GYM_IDS.items():
        if gym_id not in gym.registry:
            # max_episode_steps stays None: the environment reports truncation at its own horizon.
            gym.register(id=gym_id, entry_point="steerbench.envs.tasks:ManipulationEnv", kwargs={"task": task})


_register()

__all__ = ["ACTION_DIMS", "OBS_KEYS", "TASKS", "EnvConfig", "ManipulationEnv", "GYM_IDS", "flatten_obs", "make_env"]
