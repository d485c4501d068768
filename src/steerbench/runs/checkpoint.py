"""Agent checkpoints: the parameters of an agent's networks, compactly, and loading them back.

A checkpoint is the msgpack of ``{"actor": <parameter pytree>, "critic": <parameter pytree>}`` (the
critic's only where it was kept).  Any agent with that shape is saved the same way: a Flax struct
whose ``actor`` (and, for the SAC family, ``critic``) is a train state with ``params``
(:class:`Networks`).  Optimiser states and target networks are training state (a run's resume
file), not part of a checkpoint: leaving them out makes a checkpoint a quarter of the agent's size,
small enough to ship (``experts/lite/``).
"""

from __future__ import annotations

from typing import Any, Protocol, TypeVar

from flax import serialization

from ..errors import InputError


class Networks(Protocol):
    """What a checkpoint needs of an agent: a Flax struct with an ``actor`` train state (``.params``), and
    optionally a ``critic`` one; the learners' policies (``Learner.policy``) are such agents."""

    actor: Any

    def replace(self, **changes: Any) -> Networks:
        ...


AgentT = TypeVar("AgentT", bound=Networks)


def checkpoint_bytes(agent: Networks, with_critic: bool = True) -> bytes:
    """What a checkpoint keeps: the actor's parameters and, unless ``with_critic`` is off, the critics'.

    Optimiser states and target networks are training state (``state.pkl``),
    not part of a checkpoint: leaving them out makes a checkpoint a quarter of
    the agent's size, small enough to ship.
    """
    state = {"actor": agent.actor.params}
    if with_critic:
        state["critic"] = agent.critic.params
    return serialization.msgpack_serialize(serialization.to_state_dict(state))


def agent_from_checkpoint(template: AgentT, data: bytes, where: str = "checkpoint") -> AgentT:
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
