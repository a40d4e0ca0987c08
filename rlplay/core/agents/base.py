"""The one small protocol every agent implements, tabular or deep.

The session drives an agent with four calls, in this order, for every env step::

    action = agent.act(obs)                       # exploratory (ε-greedy for value methods)
    update = agent.learn(Transition(...))         # learn from what happened; says what it did
    ...                                           # at the end of an episode:
    agent.end_episode()                           # per-episode schedules, Monte-Carlo updates

and reads it with ``greedy`` (evaluation), ``view`` (what a UI draws) and
``state_dict``/``load_state_dict`` (save and load). Hyperparameters live in ``agent.config``,
a dataclass made with :func:`rlplay.core.params.hp`; ``agent.set`` changes one between any two
steps and it takes effect at the next one.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping, NamedTuple, Reversible, Sequence

import gymnasium as gym
import numpy as np

from rlplay.core.optimum import Model
from rlplay.core.params import as_dict, with_value


class Transition(NamedTuple):
    # NamedTuples, not frozen dataclasses: built on every env step, and ~4x cheaper to create.
    obs: Any
    action: int
    reward: float
    next_obs: Any
    terminated: bool  # the episode really ended: do not bootstrap from next_obs
    truncated: bool  # cut by a time limit: next_obs still has a value


def n_step_return(queue: Reversible[tuple[Any, float]], gamma: float, tail: float) -> float:
    """Σ γ^k R_k over the queue's (what, reward) pairs, oldest first, then γ^len · tail: the n-step methods' G."""
    g = tail
    for _, reward in reversed(queue):
        g = reward + gamma * g
    return g


class Update(NamedTuple):
    """What one ``learn`` call did, with the numbers, for the step inspector."""

    kind: str  # "td" (tabular update), "sweep", "improve" (a policy update), "stored" (no update yet), "batch", "episode"
    td_target: float | None = None
    td_error: float | None = None
    q_before: float | None = None
    q_after: float | None = None
    next_action: int | None = None  # SARSA's a'
    loss: float | None = None
    note: str = ""
    # What a defect switched on changed in this step (see params ``bug``), shown in the warning colour.
    bug_note: str = ""


@dataclass(frozen=True)
class World:
    """What an agent may know about its environment."""

    observation_space: gym.Space
    action_space: gym.spaces.Discrete
    action_names: tuple[str, ...]
    model: Model | None = None  # P[s][a] = [(p, s', r, terminated), ...]
    bounds: tuple[tuple[float, ...], tuple[float, ...]] | None = None  # the scene's box for a Box observation (tile coding)
    initial_policy: np.ndarray | None = None  # an action per state to start policy evaluation from (Example 4.2's π0)
    legal_actions: Sequence[int] | None = None  # per state, how many actions (0 … n − 1) it has; None: all of them

    @classmethod
    def of_env(cls, env: Any, bounds: Any = None) -> "World":
        """What an agent may know of ``env`` (made by ``rlplay.core.envs.make_env``): spaces, names, model."""
        unwrapped = env.unwrapped
        return cls(
            observation_space=env.observation_space,
            action_space=env.action_space,
            action_names=tuple(getattr(unwrapped, "action_names", ())) or tuple(str(i) for i in range(env.action_space.n)),
            model=getattr(unwrapped, "P", None), bounds=bounds, initial_policy=getattr(unwrapped, "initial_policy", None),
            legal_actions=getattr(unwrapped, "legal_actions", None),
        )

    @property
    def n_actions(self) -> int:
        return int(self.action_space.n)

    @property
    def n_states(self) -> int | None:
        space = self.observation_space
        return int(space.n) if isinstance(space, gym.spaces.Discrete) else None


@dataclass(frozen=True)
class AgentView:
    """Everything a UI draws of an agent, copied so the trainer can go on changing the originals."""

    current: Mapping[str, Any] = field(default_factory=dict)  # e.g. {"q": (...)} or {"probs": (...), "value": v}
    q_table: np.ndarray | None = None  # states × actions (tabular)
    values: np.ndarray | None = None  # one value per state (grids): max Q, V or the critic
    greedy: np.ndarray | None = None  # greedy action per state (grids)
    policy: np.ndarray | None = None  # π(a|s), states × actions (DP agents): arrows for every action with π > 0
    stats: Mapping[str, Any] = field(default_factory=dict)  # loss, replay fill, sweeps, ...
    internals: Any = None  # a deep agent's Internals (rlplay.core.agents.internals): the internals panel's data
    surface: np.ndarray | None = None  # a value over a 2-D observation's box (Mountain Car's cost-to-go), fixed size
    surface_bounds: tuple[tuple[float, ...], tuple[float, ...]] | None = None  # that box: (low, high)
    copied: np.ndarray | None = None  # a big world's view of some states: which (sorted), the rest NaN (rlplay.core.run.wire)


class Agent(ABC):
    algo: ClassVar[str]  # the name used in scenes and on the command line
    Config: ClassVar[type]  # its hyperparameter dataclass
    tabular: ClassVar[bool] = True  # needs a discrete observation space (continuous ones get discretised)
    needs_model: ClassVar[bool] = False  # needs the transition model P (value iteration)
    needs_box: ClassVar[bool] = False  # needs a continuous (Box) observation (tile coding)
    summary: ClassVar[str] = ""
    # The update in one line of plain text, shown with the algorithm so the inspector's numbers
    # (target, TD error, loss) have a meaning; every registered agent sets it.
    update_rule: ClassVar[str] = ""
    # Learns about the policy it runs: an action someone else chose is learned from all the same,
    # but the estimate is no longer of its own policy (the inspector says so).
    on_policy: ClassVar[bool] = False
    # Set by a session training for a UI, told (done, total) after each gradient step of a long
    # round, so the round can be shown while it runs (rlplay.core.run.snapshot.learning_progress).
    progress: Any = None

    def __init__(self, world: World, config: Any, seed: int) -> None:
        self.world = world
        self.config = config
        self.rng = np.random.default_rng(seed)

    # --- acting and learning ---------------------------------------------------------------
    @abstractmethod
    def act(self, obs: Any) -> int:
        """The action to take while training (exploratory)."""

    @abstractmethod
    def greedy(self, obs: Any) -> int:
        """The best action by the agent's current estimate (ε = 0)."""

    def sample(self, obs: Any, rng: np.random.Generator) -> int:
        """An action drawn from the agent's own policy with ``rng`` (a scene's sampled evaluation,
        for a stochastic optimum); agents without a stochastic policy act greedily."""
        return self.greedy(obs)

    def greedy_batch(self, observations: list[Any]) -> list[int]:
        """``greedy`` for several observations at once (deep agents: one forward pass for all)."""
        return [self.greedy(obs) for obs in observations]

    @abstractmethod
    def learn(self, t: Transition) -> Update:
        """Learn from one transition and say what was done."""

    def taken_over(self) -> None:
        """The next action is chosen by someone else (a person playing): drop any action chosen ahead."""

    def end_episode(self) -> Update | None:
        """Called once after the last transition of every episode. Default: multiplicative ε decay."""
        cfg = self.config
        if hasattr(cfg, "epsilon_decay") and cfg.epsilon_decay != 1.0:
            self.config = with_value(cfg, "epsilon", max(cfg.epsilon_min, cfg.epsilon * cfg.epsilon_decay))
        return None

    # --- hyperparameters -------------------------------------------------------------------
    def set(self, name: str, value: Any) -> None:
        """Change one hyperparameter (validated); it takes effect at the next step."""
        self.config = with_value(self.config, name, value, running=True)
        self.config_changed(name)

    def config_changed(self, name: str) -> None:
        """Hook for agents that must push a new value somewhere (an optimiser's lr, say)."""

    def hyperparameters(self) -> dict[str, Any]:
        return as_dict(self.config)

    @property
    def epsilon(self) -> float | None:
        return getattr(self.config, "epsilon", None)

    # --- display ---------------------------------------------------------------------------
    @abstractmethod
    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        """What a UI shows, for the current observation ``obs``. ``states``: only these states'
        rows need to be right (a UI showing part of a big world); others may be NaN."""

    # --- save and load ---------------------------------------------------------------------
    @abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """Learned state: numpy arrays and JSON-able values (deep agents: a ``"torch"`` entry)."""

    @abstractmethod
    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore what ``state_dict`` returned; raise ValueError if it does not fit."""
