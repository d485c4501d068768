"""robosuite tasks behind the Gymnasium API, and scripted experts.

The tasks are registered with Gymnasium by the package import (``steerbench``)::

    import gymnasium as gym, steerbench
    env = gym.make("steerbench/Lift-v0", action_mode="position")
"""

from .tasks import ACTION_DIMS, OBS_KEYS, TASKS, EnvConfig, ManipulationEnv, flatten_obs, make_env

__all__ = ["ACTION_DIMS", "OBS_KEYS", "TASKS", "EnvConfig", "ManipulationEnv", "flatten_obs", "make_env"]
