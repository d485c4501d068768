"""The paper's Table 4 (Appendix B.2.5): the hyper-parameters it reports, as printed there.

Its own module because two renderers read it: ``hyperparameters`` (Table 4,
the paper's values beside the runs') and ``run_curves`` (the runs figures'
footnotes, which name the paper's UTD ratio and budget beside the lite core's).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperRow:
    section: str
    parameter: str
    key: str  # dotted path into run.json
    paper: str  # the paper's Table 4 value, as printed there
    algorithm: str | None = None  # read from this algorithm's runs only


# The paper's Table 4 (Appendix B.2.5), in its order.  "MLP with Gaussian head" and "Adam" are not settings here
# (the only architecture and optimiser the code has); its "BC decay type: per-timestep exponential" is steer.py's.
PAPER_TABLE4 = (
    PaperRow("core RL", "hidden layers", "settings.runs.sac.hidden_dims", "3 layers of width 256"),
    PaperRow("core RL", "actor learning rate", "settings.runs.sac.actor_lr", "3e-4"),
    PaperRow("core RL", "critic learning rate", "settings.runs.sac.critic_lr", "3e-4"),
    PaperRow("core RL", "discount", "settings.runs.sac.discount", "0.99"),
    PaperRow("core RL", "soft update (tau)", "settings.runs.sac.tau", "0.005"),
    PaperRow("core RL", "UTD ratio", "settings.runs.sac.utd_ratio", "5"),
    PaperRow("core RL", "batch size", "settings.runs.sac.batch_size", "256"),
    PaperRow("core RL", "replay buffer size", "settings.runs.replay_capacity", "1e6"),
    PaperRow("STEER", "BC weight (initial lambda_0)", "settings.algorithm.lambda_0", "1.0", "steer"),
    PaperRow("STEER", "BC decay rate (epsilon)", "settings.algorithm.decay", "5e-4 (lift), 1e-4 (can)", "steer"),
    PaperRow("intervention model", "stagnation window (k)", "human_model.gate.k", "9"),
    PaperRow("intervention model", "stagnation threshold (delta)", "human_model.gate.delta", "-0.158"),
    PaperRow("intervention model", "true positive rate (alpha)", "human_model.gate.alpha", "0.599"),
    PaperRow("budget", "environment steps per run", "settings.runs.total_steps", "40k (simulation)"),
)


def paper_value(key: str) -> str:
    """The paper's Table 4 value of the setting at ``key`` (a dotted path into run.json)."""
    for row in PAPER_TABLE4:
        if row.key == key:
            return row.paper
    raise KeyError(f"the paper's Table 4 has no row for {key!r}")
