"""Learning agents: the SAC/RLPD core; one module per learning algorithm builds on it."""
