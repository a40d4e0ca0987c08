"""The algorithms, by the names used in scenes and on the command line.

Modules are imported only when an algorithm is used, and deep-agent modules import torch only
when an agent is built: listing, validating and tabular training never pay for torch.
"""

from __future__ import annotations

import importlib
from typing import Any

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.errors import RlplayError
from rlplay.core.params import build_config

__all__ = ["ALGORITHMS", "Agent", "AgentView", "Transition", "Update", "World", "agent_class", "make_config", "require"]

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
    "epsilon-greedy": "rlplay.core.agents.epsilon_greedy:EpsilonGreedy",
    "ucb": "rlplay.core.agents.ucb:UCB",
    "gradient-bandit": "rlplay.core.agents.gradient_bandit:GradientBandit",
    "td-prediction": "rlplay.core.agents.td_prediction:TDPrediction",
    "mc-prediction": "rlplay.core.agents.td_prediction:MCPrediction",
    "n-step-sarsa": "rlplay.core.agents.n_step_sarsa:NStepSarsa",
    "double-q": "rlplay.core.agents.double_q:DoubleQ",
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


def require(algo: str) -> str:
    """``algo``, if it names an algorithm; RlplayError listing the algorithms otherwise."""
    if algo not in ALGORITHMS:
        raise RlplayError(f"unknown algorithm {algo!r}; expected one of {', '.join(ALGORITHMS)}")
    return algo


def agent_class(algo: str) -> type[Agent]:
    module, _, cls = ALGORITHMS[algo].partition(":")
    return getattr(importlib.import_module(module), cls)


def make_config(algo: str, params: dict[str, Any], prefix: str = "") -> Any:
    return build_config(agent_class(algo).Config, params, prefix=prefix)
