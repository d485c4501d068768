"""Agent checkpoints: the parameters of an agent's networks, compactly, and loading them back.

Optimiser states and target networks are training state (a run's resume
file), not part of a checkpoint: leaving them out makes a checkpoint a quarter
of the agent's size, small enough to ship (``experts/lite/``).
"""

from __future__ import annotations

from flax import serialization

from ..agents.sac import SACAgent
from ..errors import InputError


def checkpoint_bytes(agent: SACAgent, with_critic: bool = True) -> bytes:
    """What an expert checkpoint keeps: the actor's parameters and, unless ``with_critic`` is off, the critics'.

    Optimiser states and target networks are training state (``state.pkl``),
    not part of an expert: leaving them out makes a checkpoint a quarter of
    the agent's size, small enough to ship.
    """
    state = {"actor": agent.actor.params}
    if with_critic:
        state["critic"] = agent.critic.params
    return serialization.msgpack_serialize(serialization.to_state_dict(state))


def agent_from_checkpoint(template: SACAgent, data: bytes, where: str = "checkpoint") -> SACAgent:
    """``template`` with the actor (and, if the checkpoint has them, the critics) of a saved checkpoint."""
    try:
        state = serialization.msgpack_restore(data)
        agent = template.replace(actor=template.actor.replace(
            params=serialization.from_state_dict(template.actor.params, state["actor"])))
        if "critic" in state:
            agent = agent.replace(critic=agent.critic.replace(
                params=serialization.from_state_dict(template.critic.params, state["critic"])))
    except (KeyError, ValueError, TypeError) as error:
        raise InputError(f"{where}: not an expert checkpoint of this network shape ({error})") from None
    return agent
