"""Greedy episodes: an agent's greedy policy played on envs of their own, one episode per reset seed.

Functions of the agent, a maker of fresh envs and the seeds alone: the training env and the
run's RNGs are never touched, so evaluating changes nothing that training does afterwards.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from rlplay.core.agents.base import Agent
from rlplay.core.envs import step_limit

EVAL_CAP = 1000  # step cap for evaluation episodes where the env has no limit of its own
WAVE = 10  # episodes played together before an evaluation asks whether it is decided


def play_greedy(agent: Agent, new_env: Callable[[], Any], seeds: list[int],
                stop: Callable[[], bool], sampled: bool = False) -> list[float] | None:
    """The return of one greedy episode per seed, each capped at the env's step limit (else
    :data:`EVAL_CAP`); None if ``stop`` said so first (checked every episode, or every lockstep).

    ``sampled`` (a scene whose optimum is stochastic: ``evaluation = "sampled"``): act by the
    policy's own draws instead, from a stream of each episode's seed, so the same episode draws
    the same and training's stream is never touched."""
    if type(agent).greedy_batch is not Agent.greedy_batch and not sampled:
        return _in_lockstep(agent, new_env, seeds, stop)
    env = new_env()
    cap = step_limit(env) or EVAL_CAP
    greedy = agent.greedy
    returns = []
    try:
        for episode_seed in seeds:
            if stop():
                return None
            if sampled:
                draws = np.random.default_rng([episode_seed, 2])
                greedy = lambda obs: agent.sample(obs, draws)  # noqa: E731
            obs, _ = env.reset(seed=episode_seed)
            total = 0.0
            for _ in range(cap):
                obs, reward, terminated, truncated, _ = env.step(greedy(obs))
                total += float(reward)
                if terminated or truncated:
                    break
            returns.append(total)
    finally:
        env.close()
    return returns


def play_until_decided(agent: Agent, new_env: Callable[[], Any], seeds: list[int], stop: Callable[[], bool],
                       sampled: bool, decided: Callable[[list[float]], bool] | None) -> list[float] | None:
    """:func:`play_greedy`, in waves of :data:`WAVE` episodes, stopping after the first wave at which
    ``decided(returns so far)``; with ``decided`` None, all of them at once (the same returns)."""
    if decided is None:
        return play_greedy(agent, new_env, seeds, stop, sampled)
    returns: list[float] = []
    for start in range(0, len(seeds), WAVE):
        played = play_greedy(agent, new_env, seeds[start:start + WAVE], stop, sampled)
        if played is None:
            return None
        returns += played
        if decided(returns):
            break
    return returns


def _in_lockstep(agent: Agent, new_env: Callable[[], Any], seeds: list[int], stop: Callable[[], bool],
                 width: int = 50) -> list[float] | None:
    """Up to ``width`` episodes at a time, one env each, all actions from one forward pass."""
    returns: list[float] = []
    for start in range(0, len(seeds), width):
        envs = [new_env() for _ in seeds[start:start + width]]
        try:
            obs = [env.reset(seed=s)[0] for env, s in zip(envs, seeds[start:])]
            totals = [0.0] * len(envs)
            live = list(range(len(envs)))
            for _ in range(step_limit(envs[0]) or EVAL_CAP):
                if stop():
                    return None
                still = []
                for i, action in zip(live, agent.greedy_batch([obs[i] for i in live])):
                    obs[i], reward, terminated, truncated, _ = envs[i].step(action)
                    totals[i] += float(reward)
                    if not (terminated or truncated):
                        still.append(i)
                live = still
                if not live:
                    break
            returns += totals
        finally:
            for env in envs:
                env.close()
    return returns
