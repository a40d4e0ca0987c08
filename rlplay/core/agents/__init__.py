"""The algorithms, by the names used in scenes and on the command line.

Modules are imported only when an algorithm is used, and deep-agent modules import torch only
when an agent is built: listing, validating and tabular training never pay for torch.

A name is a built-in (``ALGORITHMS``), an installed plugin (entry-point group ``rlplay.agents``),
``PATH.py:ClassName`` or ``package.module:ClassName``: :func:`require` resolves them all
(:mod:`rlplay.core.agents.loading`), and says in one line why a name cannot be used.
"""

from __future__ import annotations

from typing import Any

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import build_config

__all__ = ["ALGORITHMS", "Agent", "AgentView", "Transition", "Update", "World", "agent_class", "require",
           "names", "origin", "make_config"]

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
    "semi-gradient-sarsa": "rlplay.core.agents.semi_gradient_sarsa:SemiGradientSarsa",
    "n-step-semi-gradient-sarsa": "rlplay.core.agents.nstep_semi_gradient_sarsa:NStepSemiGradientSarsa",
    "gradient-mc": "rlplay.core.agents.gradient_mc:GradientMonteCarlo",
    "semi-gradient-td": "rlplay.core.agents.semi_gradient_td:SemiGradientTD",
    "n-step-semi-gradient-td": "rlplay.core.agents.nstep_semi_gradient_td:NStepSemiGradientTD",
    "reinforce-linear": "rlplay.core.agents.linear_reinforce:LinearReinforce",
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
    """``algo``, if it names an algorithm that loads; RlplayError (one line: the file or the
    known names, and what is wrong) otherwise."""
    agent_class(algo)
    return algo


def agent_class(algo: str) -> type[Agent]:
    """The class ``algo`` names (see :mod:`rlplay.core.agents.loading`)."""
    from rlplay.core.agents import loading

    return loading.load(algo, ALGORITHMS)


def names() -> list[str]:
    """Every algorithm name there is without naming a file: built-ins, then plugins."""
    from rlplay.core.agents import loading

    return [*ALGORITHMS, *(n for n in loading.plugins() if n not in ALGORITHMS)]


def origin(algo: str) -> str:
    """Where ``algo`` comes from: "built-in", "plugin module:Class", or its file or module."""
    from rlplay.core.agents import loading

    if algo in ALGORITHMS:
        return "built-in"
    if not loading.is_code(algo):
        return f"plugin {loading.plugins().get(algo, '?')}"
    return f"file {loading.file_path(algo)}" if loading.is_file(algo) else f"module {algo.rpartition(':')[0]}"


def make_config(algo: str, params: dict[str, Any], prefix: str = "") -> Any:
    return build_config(agent_class(algo).Config, params, prefix=prefix)
