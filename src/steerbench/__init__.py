"""steerbench: benchmarking learning from human interventions (the STEER paper's artifact).

Layout: ``envs`` (robosuite tasks, scripted experts), ``data`` (robomimic HDF5
demos, replay), ``agents``, ``humans``, ``analysis``, ``plots``, and ``cli``.
"""

__version__ = "0.1.0"
