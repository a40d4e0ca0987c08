"""DQN (Mnih et al. 2015): Q-learning with an MLP, a replay memory and a target network.

    y = r + γ (1 − terminated) max_a' Q_target(s', a')        (Double DQN: Q_target(s', argmax_a' Q(s', a')))
    loss = Huber(Q(s, a) − y) over a minibatch sampled from the replay memory

The tutorial this project grew from had three defects that stopped it learning CartPole; here:
- a *truncated* episode (time limit) still bootstraps from s': only ``terminated`` zeroes the target;
- the target network syncs every ``target_update`` env steps (hard copy, or soft with τ < 1),
  not every 100 episodes;
- ε follows its own schedule (linear over ``exploration_steps`` env steps, or ×``epsilon_decay``
  per episode), not one decay per gradient step. Setting ε by hand ends the linear fall.

Those three defects, and two classics (no target network, a replay memory of one), are settings
named ``bug_*``, off by default, so their effect can be switched on and watched; the step
inspector says what one changed in the step's target.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import AgentView, Transition, Update, World
from rlplay.core.agents.deep import DeepAgent, DeepConfig, require
from rlplay.core.agents.internals import ActionValues, Internals, Trace
from rlplay.core.params import active_bugs, hp

TUTORIAL_SYNC_EPISODES = 100  # the tutorial synced its target network every 100 episodes
Q_SAMPLE = 128  # stored states the internals panel's Q(s, ·) statistics are taken over
RECORD_EVERY = 32  # gradient steps between two recorded in the internals trace: 0.3-0.5% of the training (16: 0.5-0.9%)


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
    restart_after: int = hp(0, "Restart from fresh weights after this many evaluations without a new best, until solved (0: never).",
                            low=0, recorded_only_on=True)
    bug_truncation_ends: bool = hp(False, "Tutorial bug: a time-limit cut counts as a real end, so the target drops V(s′).", bug=True)
    bug_target_every_100_episodes: bool = hp(False, "Tutorial bug: the target network syncs every 100 episodes, not every target_update steps.", bug=True)
    bug_epsilon_per_gradient_step: bool = hp(False, "Tutorial bug: ε decays once per gradient step (a linear fall counts gradient steps).", bug=True)
    bug_no_target_network: bool = hp(False, "Classic bug: no target network; the Q-network bootstraps from itself.", bug=True)
    bug_replay_of_one: bool = hp(False, "Classic bug: a replay memory of one; each gradient step learns from the latest transition alone.", bug=True)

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
        self.last_idx: np.ndarray | None = None  # the rows of the last batch

    def add(self, obs: Any, action: int, reward: float, next_obs: Any, terminated: bool) -> None:
        i = self._at
        self.obs[i], self.actions[i], self.rewards[i] = obs, action, reward
        self.next_obs[i], self.terminated[i] = next_obs, terminated
        self._at = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
        return self._rows(rng.integers(0, self.size, size=n))

    def last_ages(self) -> np.ndarray:
        """Env steps since each transition of the last batch was stored (0: the newest)."""
        return (self._at - 1 - self.last_idx) % self.capacity

    def latest(self) -> tuple[np.ndarray, ...]:
        """A batch of the newest transition alone (a replay memory of one)."""
        return self._rows(np.array([(self._at - 1) % self.capacity]))

    def _rows(self, idx: np.ndarray) -> tuple[np.ndarray, ...]:
        self.last_idx = idx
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
            self.q_net = self.network(self.n_actions)
            self.target_net = self.network(self.n_actions)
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
        self.gradient_steps_done = 0
        self._drawn: tuple | None = None  # (rounds traced, series, histograms, Q over replay) last made
        self.episodes = 0  # finished, for the tutorial's sync every 100 episodes
        self.synced_at = 0  # env step of the last target sync
        self.trace = Trace(("loss", "grad_norm", "td_abs", "q_mean", "age", "epsilon"))
        self._round: list[tuple[float, float | None, float, float, float]] = []  # this round's gradient steps

    # --- exploration -----------------------------------------------------------------------
    @property
    def epsilon(self) -> float:
        return self._epsilon

    def _scheduled_epsilon(self, steps: int) -> float:
        cfg = self.config
        if not self.linear:
            return self._epsilon
        frac = min(1.0, steps / cfg.exploration_steps)
        return max(cfg.epsilon_min, self.epsilon_start + frac * (cfg.epsilon_min - self.epsilon_start))

    def _decay_epsilon(self) -> None:
        cfg = self.config
        if not self.linear and cfg.epsilon_decay != 1.0:
            self._epsilon = max(cfg.epsilon_min, self._epsilon * cfg.epsilon_decay)

    def end_episode(self) -> Update | None:
        cfg = self.config
        self.episodes += 1
        if not cfg.bug_epsilon_per_gradient_step:
            self._decay_epsilon()
        if cfg.bug_target_every_100_episodes and self.episodes % TUTORIAL_SYNC_EPISODES == 0:
            self._update_target()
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
        ends = t.terminated or (cfg.bug_truncation_ends and t.truncated)
        self.memory.add(raw_obs, t.action, t.reward, raw_next, ends)
        if not cfg.bug_epsilon_per_gradient_step:
            self._epsilon = self._scheduled_epsilon(self.steps)
        if self.steps % cfg.target_update == 0 and not cfg.bug_target_every_100_episodes:
            self._update_target()
        if self.steps <= cfg.learning_starts or self.steps % cfg.train_freq != 0:
            waiting = cfg.learning_starts - self.steps
            note = f"stored in replay; learning starts in {waiting} steps" if waiting >= 0 else "stored in replay, no update this step"
            return Update("stored", note=note, bug_note=self._truncation_note(t) if t.truncated and cfg.bug_truncation_ends else "")
        q_before = float(self.forward("q", t.obs)[t.action])
        losses = []
        for i in range(cfg.gradient_steps):
            losses.append(self._gradient_step())
            if self.progress is not None:  # the playground shows the round as it goes
                self.progress(i + 1, cfg.gradient_steps)
        loss = float(np.mean(losses))
        self.check_finite(loss)
        self.last_loss = loss
        if self._round:
            self._trace_round()
        target = t.reward + (0.0 if ends else cfg.gamma * self._next_value(t.next_obs))
        batch = "the latest transition alone" if cfg.bug_replay_of_one else f"batches of {cfg.batch_size}"
        return Update("batch", td_target=target, td_error=target - q_before, q_before=q_before,
                      q_after=float(self.forward("q", t.obs)[t.action]), loss=loss, bug_note=self._bug_note(t),
                      note=f"{cfg.gradient_steps} gradient step(s) on {batch} from {self.memory.size} stored")

    def _gradient_step(self) -> float:
        import torch

        from rlplay.core.agents import _torch

        cfg = self.config
        batch = self.memory.latest() if cfg.bug_replay_of_one else self.memory.sample(self.rng, cfg.batch_size)
        obs, actions, rewards, next_obs, terminated = batch
        x, x2 = self.codec.batch(obs), self.codec.batch(next_obs)
        with torch.no_grad():
            next_q = (self.q_net if cfg.bug_no_target_network else self.target_net)(x2)
            if cfg.double_dqn:
                best = self.q_net(x2).argmax(dim=1, keepdim=True)
                next_v = next_q.gather(1, best).squeeze(1)
            else:
                next_v = next_q.max(dim=1).values
            # 1 − terminated as Tensor.__rsub__ computes it (rsub), without its Python wrappers.
            y = torch.from_numpy(rewards) + cfg.gamma * torch.rsub(torch.from_numpy(terminated), 1.0) * next_v
        q = self.q_net(x).gather(1, torch.from_numpy(actions).unsqueeze(1)).squeeze(1)
        loss_fn = torch.nn.functional.smooth_l1_loss if cfg.loss == "huber" else torch.nn.functional.mse_loss
        loss = loss_fn(q, y)
        # Gradient norms cost a pass of their own without clipping: then only the traced steps are measured.
        record = self.record_internals and self.gradient_steps_done % RECORD_EVERY == 0
        norm = _torch.descend(self.optimiser, loss, self.q_params, cfg.max_grad_norm, measure=record)
        self.gradient_steps_done += 1
        if cfg.bug_epsilon_per_gradient_step:
            self._decay_epsilon()
            self._epsilon = self._scheduled_epsilon(self.gradient_steps_done)
        value = float(loss.item())
        if record:
            self._record_step(value, norm, q, y)
        return value

    def _record_step(self, loss: float, norm: float | None, q: Any, y: Any) -> None:
        """Keep a traced gradient step's numbers for its round's point (see :meth:`_trace_round`):
        its loss, gradient norm, TD errors, mean Q and the mean age of its batch. The means are
        the ufuncs' own reductions: np.mean's Python layers were a third of the trace's cost."""
        td = (q.detach() - y).numpy()
        ages = self.memory.last_ages()
        self._round.append((loss, norm, td, float(np.add.reduce(q.detach().numpy())) / len(td),
                            float(np.add.reduce(ages)) / len(ages), float(np.add.reduce(np.abs(td))) / len(td)))

    def _trace_round(self) -> None:
        """One point per training round in the internals' series: the means over its recorded gradient steps."""
        rows, self._round = self._round, []
        norms = [r[1] for r in rows if r[1] is not None]
        n = len(rows)
        self.trace.td_errors.append(rows[0][2] if n == 1 else np.concatenate([r[2] for r in rows]))
        self.trace.add(loss=sum(r[0] for r in rows) / n, grad_norm=sum(norms) / len(norms) if norms else None,
                       td_abs=sum(r[5] for r in rows) / n, q_mean=sum(r[3] for r in rows) / n,
                       age=sum(r[4] for r in rows) / n, epsilon=self._epsilon)

    def _next_value(self, next_obs: Any, *, bugs: bool = True) -> float:
        """The bootstrap value of s' exactly as the batch update computes it (``bugs`` off: as it would without them)."""
        source = "q" if bugs and self.config.bug_no_target_network else "target"
        next_q = self.forward(source, next_obs)
        if self.config.double_dqn:
            return float(next_q[int(np.argmax(self.forward("q", next_obs)))])
        return float(next_q.max())

    def _truncation_note(self, t: Transition) -> str:
        value = self._next_value(t.next_obs)
        return f"truncated: bootstraps from V(s′) = {value:.4g} — with the bug, 0"

    def _bug_note(self, t: Transition) -> str:
        """What the defects switched on changed in this step's target, one line each."""
        cfg = self.config
        lines = []
        if cfg.bug_truncation_ends and t.truncated:
            lines.append(self._truncation_note(t))
        if cfg.bug_no_target_network and not t.terminated:
            lines.append(f"V(s′) = {self._next_value(t.next_obs):.4g} from the Q-network itself"
                         f" — without the bug {self._next_value(t.next_obs, bugs=False):.4g}")
        if cfg.bug_target_every_100_episodes:
            lines.append(f"target {self.steps - self.synced_at:,} steps old — without the bug ≤ {cfg.target_update - 1:,}")
        if cfg.bug_epsilon_per_gradient_step:
            lines.append(f"ε {self._epsilon:.3g} after {self.gradient_steps_done:,} gradient steps"
                         f" — without the bug {self._epsilon_without_bug():.3g}")
        if cfg.bug_replay_of_one:
            lines.append(f"a batch of this transition alone — without the bug {cfg.batch_size} of {self.memory.size:,}")
        return "\n".join(lines)

    def _epsilon_without_bug(self) -> float:
        cfg = self.config
        if self.linear:
            return self._scheduled_epsilon(self.steps)
        return max(cfg.epsilon_min, self.epsilon_start * cfg.epsilon_decay ** self.episodes)

    def _update_target(self) -> None:
        import torch

        self.synced_at = self.steps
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
            greedy=None if table is None else table.argmax(axis=1), stats=stats, internals=self.internals(),
        )

    def internals(self) -> Internals:
        cfg = self.config
        memory, trace = self.memory, self.trace
        if cfg.bug_target_every_100_episodes:
            left = TUTORIAL_SYNC_EPISODES - self.episodes % TUTORIAL_SYNC_EPISODES
            sync = f"in {left} episode{'s' * (left != 1)}"
        else:
            sync = f"in {cfg.target_update - self.steps % cfg.target_update:,} steps"
        facts = (("replay", f"{memory.size:,} / {memory.capacity:,}"),
                 ("target sync", "never (no target network)" if cfg.bug_no_target_network else sync),
                 ("grad steps", f"{self.gradient_steps_done:,} (1 in {RECORD_EVERY} traced)"))
        if self._drawn is None or self._drawn[0] != trace.updates:  # made again only once more is traced
            td = trace.td_histogram()
            self._drawn = (trace.updates, trace.frozen(), () if td is None else (td,), self._q_over_replay())
        _, series, histograms, q_values = self._drawn
        return Internals(self.algo, self.gradient_steps_done, series, histograms, facts, q_values, tuple(active_bugs(cfg)))

    def _q_over_replay(self) -> ActionValues | None:
        """Q(s, ·) over up to Q_SAMPLE stored states, evenly spread (no random draw: the run's RNG is its own)."""
        import torch

        size = self.memory.size
        if size == 0:
            return None
        idx = np.unique(np.linspace(0, size - 1, min(size, Q_SAMPLE)).astype(np.int64))
        with torch.no_grad():
            q = self.q_net(self.codec.batch(self.memory.obs[idx])).numpy()
        names = self.world.action_names
        return ActionValues(tuple(names), tuple(map(float, q.mean(axis=0))), tuple(map(float, q.std(axis=0))), len(idx))

    # --- save and load ---------------------------------------------------------------------
    def extra_state(self) -> dict[str, Any]:
        # The replay memory is not saved: a loaded agent acts and evaluates; training refills it.
        return {"epsilon_now": self._epsilon, "epsilon_start": self.epsilon_start, "linear": self.linear}

    def load_extra_state(self, state: Mapping[str, Any]) -> None:
        self._epsilon = float(state.get("epsilon_now", self._epsilon))
        self.epsilon_start = float(state.get("epsilon_start", self.epsilon_start))
        self.linear = bool(state.get("linear", self.linear))
