"""The algorithms, by the names used in scenes and on the command line.

Modules are imported only when an algorithm is used, and deep-agent modules import torch only
when an agent is built: listing, validating and tabular training never pay for torch.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import build_config

if TYPE_CHECKING:
    from rlplay.core.world.scenes import Scene

__all__ = ["ALGORITHMS", "Agent", "AgentView", "Transition", "Update", "World", "agent_class", "make_config", "fit_problem"]

ALGORITHMS: dict[str, str] = {
    "q-learning": "rlplay.core.agents.q_learning:QLearning",
    "sarsa": "rlplay.core.agents.sarsa:Sarsa",
    "expected-sarsa": "rlplay.core.agents.expected_sarsa:ExpectedSarsa",
    "value-iteration": "rlplay.core.agents.value_iteration:ValueIteration",
    "policy-evaluation": "rlplay.core.agents.policy_evaluation:PolicyEvaluation",
    "policy-iteration": "rlplay.core.agents.policy_iteration:PolicyIteration",
    "sarsa-lambda": "rlplay.core.agents.sarsa_lambda:SarsaLambda",
    "q-lambda": "rlplay.core.agents.q_lambda:QLambda",
    "dyna-q": "rlplay.core.agents.dyna_q:DynaQ",
    "monte-carlo": "rlplay.core.agents.monte_carlo:MonteCarlo",
}

DEEP_ALGORITHMS: dict[str, str] = {
    "dqn": "rlplay.core.agents.dqn:DQN",
    "reinforce": "rlplay.core.agents.reinforce:Reinforce",
    "actor-critic": "rlplay.core.agents.actor_critic:ActorCritic",
    "ppo": "rlplay.core.agents.ppo:PPO",
}


def _available_deep() -> None:
    """Deep agents join the list once their module exists (importlib finds it without importing torch)."""
    import importlib.util

    for name, target in DEEP_ALGORITHMS.items():
        if importlib.util.find_spec(target.split(":")[0]) is not None:
            ALGORITHMS[name] = target


_available_deep()


def agent_class(algo: str) -> type[Agent]:
    module, _, cls = ALGORITHMS[algo].partition(":")
    return getattr(importlib.import_module(module), cls)


def make_config(algo: str, params: dict[str, Any], prefix: str = "") -> Any:
    return build_config(agent_class(algo).Config, params, prefix=prefix)


def fit_problem(algo: str, scene: "Scene") -> str | None:
    """Why ``algo`` cannot run on ``scene``, or None if it can."""
    cls = agent_class(algo)
    if scene.is_grid or not (cls.needs_model or not cls.tabular):
        return None
    import gymnasium

    env = gymnasium.make(scene.env.id, **dict(scene.env.kwargs))
    has_model = hasattr(env.unwrapped, "P")
    space = env.observation_space
    env.close()
    if cls.needs_model and not has_model:
        return f"{algo} needs a transition model; {scene.env.id} has none (try q-learning or dqn)"
    if not cls.tabular and not isinstance(space, (gymnasium.spaces.Box, gymnasium.spaces.Discrete)):
        return f"{algo} needs a vector or discrete observation; {scene.env.id} has a {type(space).__name__} (try monte-carlo or q-learning)"
    return None


def fits(algo: str, scene: "Scene") -> bool:
    return fit_problem(algo, scene) is None
