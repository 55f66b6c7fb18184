"""The learners, one a module, and the registry of their names (``agent:`` in experiment files).

>>> from fuzzyrl.agents import agent_class
>>> agent_class("garic").__name__
'GARIC'
"""

from __future__ import annotations

from fuzzyrl.agents.acfrl import ACFRL
from fuzzyrl.agents.base import Agent, AgentConfig, ConfigError
from fuzzyrl.agents.coevolutionary_prl import CoevolutionaryPRLTeam
from fuzzyrl.agents.fql import FQL
from fuzzyrl.agents.garic import GARIC, GARICConfig
from fuzzyrl.agents.garic_q import GARICQ, MultiGARICQ
from fuzzyrl.agents.tileworld_agents import MACFRLTeam

#: registry name → agent class.
AGENTS: dict[str, type[Agent]] = {}


def register_agent(cls: type[Agent]) -> type[Agent]:
    """Add an agent class to the registry under its ``name`` (usable as a class decorator)."""
    if not cls.name:
        raise ValueError(f"{cls.__name__} has no registry name")
    AGENTS[cls.name] = cls
    return cls


def agent_class(name: str) -> type[Agent]:
    """The agent class registered as ``name``; KeyError (with the nearest name) otherwise."""
    from fuzzyrl.errors import did_you_mean

    try:
        return AGENTS[name]
    except KeyError:
        raise KeyError(f"unknown agent '{name}'" + did_you_mean(name, AGENTS)) from None


register_agent(GARIC)
register_agent(ACFRL)
register_agent(FQL)
register_agent(GARICQ)
register_agent(MultiGARICQ)
register_agent(MACFRLTeam)  # type: ignore[arg-type]  # a PettingZoo team (parallel_loop)
register_agent(CoevolutionaryPRLTeam)  # type: ignore[arg-type]  # a PettingZoo team

__all__ = [
    "AGENTS",
    "GARIC",
    "Agent",
    "AgentConfig",
    "ConfigError",
    "GARICConfig",
    "agent_class",
    "register_agent",
]
