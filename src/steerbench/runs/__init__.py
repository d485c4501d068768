"""The interactive loop shared by the expert trainer and the learning algorithms: evaluation, checkpoints."""
