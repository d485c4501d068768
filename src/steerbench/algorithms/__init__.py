"""The learning algorithms, one module each, registered by their names (docs/architecture.md) (``ALGORITHMS``).

Importing this package registers them all; ``make_algorithm(name, spec,
settings)`` builds one.  See :mod:`.base` for what an algorithm implements.
"""

from . import hg_dagger, hil, iwr, pvp, rlif, sirius, steer  # noqa: F401  (registration)
from ..runs.learner import Transition
from .base import ALGORITHMS, Algorithm, LearnerSettings, LearnerSpec, algorithm_config, make_algorithm

__all__ = ["ALGORITHMS", "Algorithm", "LearnerSettings", "LearnerSpec", "Transition", "algorithm_config",
           "make_algorithm"]
