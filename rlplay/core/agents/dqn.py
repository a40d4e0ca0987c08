"""DQN (Mnih et al. 2015): Q-learning with an MLP, a replay memory and a target network.

    y = r + γ (1 − terminated) max_a' Q_target(s', a')        (Double DQN: Q_target(s', argmax_a' Q(s', a')))
    loss = Huber(Q(s, a) − y) over a minibatch sampled from the replay memory

The tutorial this project grew from had three defects that stopped it learning CartPole; here:
- a *truncated* episode (time limit) still bootstraps from s': only ``terminated`` zeroes the target;
- the target network syncs every ``target_update`` env steps (hard copy, or soft with τ < 1),
  not every 100 episodes;
- ε follows its own schedule (linear over ``exploration_steps`` env steps, or ×``epsilon_decay``
  per episode), not one decay per gradient step. Setting ε by hand ends the linear fall.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import AgentView, Transition, Update, World
from rlplay.core.agents.deep import DeepAgent, DeepConfig, require
from rlplay.core.params import hp


@dataclass(frozen=True)
class DQNConfig(DeepConfig):
    """Settings of DQN."""

    lr: float = hp(1e-3, "Learning rate of the Adam optimiser.", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    hidden_units: int = hp(64, "Units in each hidden layer of the Q-network.", low=1, high=4096, live=False)
    epsilon: float = hp(1.0, "Exploration rate ε: chance of a random action (the schedule's start value).", low=0.0, high=1.0)
    epsilon_min: float = hp(0.05, "Where ε ends: the floor of both schedules.", low=0.0, high=1.0)
    exploration_steps: int = hp(10_000, "ε falls linearly from its start to epsilon_min over this many env steps (0: use epsilon_decay).", low=0)
    epsilon_decay: float = hp(1.0, "Without a linear fall, ε is multiplied by this after every episode (1 = no decay).", low=0.0, low_open=True, high=1.0)
    buffer_size: int = hp(100_000, "Transitions the replay memory holds (the oldest go first).", low=1, high=10_000_000, live=False)
    batch_size: int = hp(64, "Transitions per gradient step.", low=1, high=65_536, live=False)
    learning_starts: int = hp(1000, "Env steps of pure collection before the first gradient step.", low=0)
    train_freq: int = hp(4, "Env steps between training rounds.", low=1)
    gradient_steps: int = hp(1, "Gradient steps per training round.", low=1)
    target_update: int = hp(1000, "Env steps between target-network updates.", low=1)
    tau: float = hp(1.0, "Target update weight: 1 copies the Q-network, less moves the target part of the way.", low=0.0, low_open=True, high=1.0)
    double_dqn: bool = hp(False, "Double DQN: the Q-network picks a', the target network values it.")
    loss: str = hp("huber", "Loss on the TD error.", choices=("huber", "mse"))
    max_grad_norm: float = hp(10.0, "Clip the gradient's norm to this (0: no clipping).", low=0.0)

    def check(self) -> None:
        require(self.batch_size <= self.buffer_size, "batch_size",
                f"expected at most buffer_size ({self.buffer_size}), got {self.batch_size}")


class ReplayMemory:
    """A ring buffer of transitions in preallocated numpy arrays, sampled uniformly with replacement."""

    def __init__(self, capacity: int, obs_shape: tuple[int, ...], obs_dtype: Any) -> None:
        self.capacity = capacity
        self.obs = np.zeros((capacity, *obs_shape), dtype=obs_dtype)
        self.next_obs = np.zeros_like(self.obs)
        self.actions = np.zeros(capacity, dtype=np.int64)
        self.rewards = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.float32)
        self.size = 0
        self._at = 0

    def add(self, obs: Any, action: int, reward: float, next_obs: Any, terminated: bool) -> None:
        i = self._at
        self.obs[i], self.actions[i], self.rewards[i] = obs, action, reward
        self.next_obs[i], self.terminated[i] = next_obs, terminated
        self._at = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
        idx = rng.integers(0, self.size, size=n)
        return self.obs[idx], self.actions[idx], self.rewards[idx], self.next_obs[idx], self.terminated[idx]


class DQN(DeepAgent):
    algo = "dqn"
    Config = DQNConfig
    summary = "deep Q-network: replay memory, target network, ε-greedy"
    update_rule = "loss = Huber(Q(s,a) − [r + γ max_a' Q_target(s',a')]) on replayed batches"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        from rlplay.core.agents import _torch

        cfg = config
        with _torch.seeded(self.torch_seed):
            self.q_net = _torch.mlp(self.codec.dim, cfg.hidden_units, cfg.hidden_layers, self.n_actions)
            self.target_net = _torch.mlp(self.codec.dim, cfg.hidden_units, cfg.hidden_layers, self.n_actions)
        self.target_net.load_state_dict(self.q_net.state_dict())
        self.target_net.requires_grad_(False)
        self.networks = {"q": self.q_net, "target": self.target_net}
        self.q_params = list(self.q_net.parameters())
        self.optimiser = _torch.adam(self.q_params, cfg.lr)
        self.memory = ReplayMemory(cfg.buffer_size, self.codec.raw_shape, self.codec.raw_dtype)
        self.epsilon_start = cfg.epsilon
        self.linear = cfg.exploration_steps > 0  # a hand-set ε ends the linear fall
        self._epsilon = cfg.epsilon
        self.last_loss: float | None = None

    # --- exploration -----------------------------------------------------------------------
    @property
    def epsilon(self) -> float:
        return self._epsilon

    def _scheduled_epsilon(self) -> float:
        cfg = self.config
        if not self.linear:
            return self._epsilon
        frac = min(1.0, self.steps / cfg.exploration_steps)
        return max(cfg.epsilon_min, self.epsilon_start + frac * (cfg.epsilon_min - self.epsilon_start))

    def end_episode(self) -> Update | None:
        cfg = self.config
        if not self.linear and cfg.epsilon_decay != 1.0:
            self._epsilon = max(cfg.epsilon_min, self._epsilon * cfg.epsilon_decay)
        return None

    def config_changed(self, name: str) -> None:
        super().config_changed(name)
        if name == "epsilon":
            self.linear, self._epsilon = False, self.config.epsilon
        elif name == "exploration_steps":
            self.linear = self.config.exploration_steps > 0

    # --- acting ----------------------------------------------------------------------------
    def act(self, obs: Any) -> int:
        if self.rng.random() < self._epsilon:
            return int(self.rng.integers(self.n_actions))
        return self.greedy(obs)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.forward("q", obs)))

    def greedy_batch(self, observations: list[Any]) -> list[int]:
        return self.forward_batch("q", observations).argmax(axis=1).tolist()

    # --- learning --------------------------------------------------------------------------
    def learn(self, t: Transition) -> Update:
        cfg = self.config
        self.steps += 1
        raw_obs, raw_next = self.codec.raw(t.obs), self.codec.raw(t.next_obs)
        # Only a real end zeroes the bootstrap; a time-limit cut (truncated) keeps V(s').
        self.memory.add(raw_obs, t.action, t.reward, raw_next, t.terminated)
        self._epsilon = self._scheduled_epsilon()
        if self.steps % cfg.target_update == 0:
            self._update_target()
        if self.steps <= cfg.learning_starts or self.steps % cfg.train_freq != 0:
            waiting = cfg.learning_starts - self.steps
            note = f"stored in replay; learning starts in {waiting} steps" if waiting >= 0 else "stored in replay, no update this step"
            return Update("stored", note=note)
        q_before = float(self.forward("q", t.obs)[t.action])
        losses = [self._gradient_step() for _ in range(cfg.gradient_steps)]
        loss = float(np.mean(losses))
        self.check_finite(loss)
        self.last_loss = loss
        target = t.reward + (0.0 if t.terminated else cfg.gamma * self._next_value(t.next_obs))
        return Update("batch", td_target=target, td_error=target - q_before, q_before=q_before,
                      q_after=float(self.forward("q", t.obs)[t.action]), loss=loss,
                      note=f"{cfg.gradient_steps} gradient step(s) on batches of {cfg.batch_size} from {self.memory.size} stored")

    def _gradient_step(self) -> float:
        import torch

        from rlplay.core.agents import _torch

        cfg = self.config
        obs, actions, rewards, next_obs, terminated = self.memory.sample(self.rng, cfg.batch_size)
        x, x2 = self.codec.batch(obs), self.codec.batch(next_obs)
        with torch.no_grad():
            next_q = self.target_net(x2)
            if cfg.double_dqn:
                best = self.q_net(x2).argmax(dim=1, keepdim=True)
                next_v = next_q.gather(1, best).squeeze(1)
            else:
                next_v = next_q.max(dim=1).values
            y = torch.from_numpy(rewards) + cfg.gamma * (1.0 - torch.from_numpy(terminated)) * next_v
        q = self.q_net(x).gather(1, torch.from_numpy(actions).unsqueeze(1)).squeeze(1)
        loss_fn = torch.nn.functional.smooth_l1_loss if cfg.loss == "huber" else torch.nn.functional.mse_loss
        loss = loss_fn(q, y)
        _torch.descend(self.optimiser, loss, self.q_params, cfg.max_grad_norm)
        return float(loss.item())

    def _next_value(self, next_obs: Any) -> float:
        """The bootstrap value of s' exactly as the batch update computes it."""
        next_q = self.forward("target", next_obs)
        if self.config.double_dqn:
            return float(next_q[int(np.argmax(self.forward("q", next_obs)))])
        return float(next_q.max())

    def _update_target(self) -> None:
        import torch

        tau = self.config.tau
        with torch.no_grad():
            if tau >= 1.0:
                self.target_net.load_state_dict(self.q_net.state_dict())
                return
            for target, online in zip(self.target_net.parameters(), self.q_net.parameters()):
                target.lerp_(online, tau)

    # --- display ---------------------------------------------------------------------------
    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:  # small tables: all of it
        cfg = self.config
        table = self.forward_every_state("q")
        stats = {"loss": self.last_loss, "replay": self.memory.size, "replay_capacity": cfg.buffer_size,
                 "target_sync_in": cfg.target_update - self.steps % cfg.target_update, "epsilon": self._epsilon}
        return AgentView(
            current={"q": tuple(map(float, self.forward("q", obs)))} if obs is not None else {},
            q_table=table, values=None if table is None else table.max(axis=1),
            greedy=None if table is None else table.argmax(axis=1), stats=stats,
        )

    # --- save and load ---------------------------------------------------------------------
    def extra_state(self) -> dict[str, Any]:
        # The replay memory is not saved: a loaded agent acts and evaluates; training refills it.
        return {"epsilon_now": self._epsilon, "epsilon_start": self.epsilon_start, "linear": self.linear}

    def load_extra_state(self, state: Mapping[str, Any]) -> None:
        self._epsilon = float(state.get("epsilon_now", self._epsilon))
        self.epsilon_start = float(state.get("epsilon_start", self.epsilon_start))
        self.linear = bool(state.get("linear", self.linear))
