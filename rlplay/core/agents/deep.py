"""What the deep agents share: common settings, observation encoding, live lr, NaN checks, saving.

No torch import here: the registry imports agent modules to read their Config while validating
scenes. torch comes in through :mod:`rlplay.core.agents._torch` when an agent is built.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, World
from rlplay.core.agents.internals import Internals, Trace
from rlplay.core.errors import HyperparameterError
from rlplay.core.params import hp


@dataclass(frozen=True)
class DeepConfig:
    """Settings every deep agent has."""

    lr: float = hp(1e-3, "Learning rate of the Adam optimiser.", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    gamma: float = hp(0.99, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    hidden_units: int = hp(64, "Units in each hidden layer of the network(s).", low=1, high=4096, live=False)
    hidden_layers: int = hp(2, "Number of hidden layers of the network(s).", low=0, high=8, live=False)
    activation: str = hp("relu", "The hidden layers' nonlinearity: relu, or tanh (SB3's default for PPO and A2C).",
                         choices=("relu", "tanh"), live=False)
    init: str = hp("torch", "Initial weights: torch's default, or orthogonal (SB3's and CleanRL's PPO).",
                   choices=("torch", "orthogonal"), live=False)
    threads: int = hp(1, "Threads torch may use (one is as fast as two for these small networks).", low=1, high=64, live=False)

    def check(self) -> None:
        """Cross-field rules; subclasses add theirs."""


def require(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise HyperparameterError(name, message)


class DeepAgent(Agent):
    """An agent with torch networks. Subclasses build ``self.networks`` and ``self.optimiser``."""

    tabular = False  # continuous observations go to the network as they are
    record_internals = True  # keep the internals trace (off: benchmarks/internals_cost.py's reference)

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        from rlplay.core.agents import _torch

        _torch.setup(config.threads)
        self.codec = _torch.ObsCodec(world.observation_space)
        self.n_actions = world.n_actions
        self.torch_seed = int(self.rng.integers(2**31))  # network initialisation
        self.steps = 0  # transitions learned from
        self.networks: dict[str, Any] = {}
        self.optimiser: Any = None
        self._checked: tuple[tuple, list] = ((), [])  # (networks, their parameters) for check_finite

    def restart(self, seed: int) -> None:
        """Start over in place from fresh weights, optimiser and memory drawn from ``seed``, with the
        current settings; the object stays the same, so whatever holds it (a UI, a session) goes on."""
        record = self.record_internals
        type(self).__init__(self, self.world, self.config, seed)
        self.record_internals = record

    def network(self, n_out: int, out_scale: float = 1.0) -> Any:
        """A new network from the observation to ``n_out`` outputs, shaped by the settings
        (hidden_units, hidden_layers, activation, init); call it inside ``_torch.seeded``."""
        from rlplay.core.agents import _torch

        cfg = self.config
        return _torch.mlp(self.codec.dim, cfg.hidden_units, cfg.hidden_layers, n_out, out_scale,
                          activation=cfg.activation, init=cfg.init)

    # --- hyperparameters -------------------------------------------------------------------
    def config_changed(self, name: str) -> None:
        if name == "lr":
            from rlplay.core.agents import _torch

            _torch.set_lr(self.optimiser, self.config.lr)

    # --- helpers for subclasses ------------------------------------------------------------
    def check_finite(self, loss: float) -> None:
        from rlplay.core.agents import _torch

        nets = tuple(self.networks.values())
        checked = getattr(self, "_checked", None)
        if checked is None or checked[0] != nets:  # (modules compare by identity)
            self._checked = checked = (nets, [p for net in nets for p in net.parameters()])
        _torch.check_finite(self.algo, self.steps, loss, nets, checked[1])

    def forward(self, name: str, obs: Any) -> np.ndarray:
        """One network's output for one observation, as a numpy row (no gradient)."""
        import torch

        with torch.no_grad():
            return self.networks[name](self.codec.one(obs))[0].numpy()

    def forward_batch(self, name: str, observations: list[Any]) -> np.ndarray:
        """One network's output for many observations (rows), in one pass."""
        import torch

        raw = np.asarray([self.codec.raw(obs) for obs in observations])
        with torch.no_grad():
            return self.networks[name](self.codec.batch(raw)).numpy()

    def forward_every_state(self, name: str) -> np.ndarray | None:
        """One network's output for every state of a grid (states × outputs), or None."""
        import torch

        states = self.codec.every_state()
        if states is None:
            return None
        with torch.no_grad():
            return self.networks[name](states).numpy().copy()

    # --- save and load ---------------------------------------------------------------------
    def extra_state(self) -> dict[str, Any]:
        """Counters and numpy arrays to save besides the networks (JSON-able values or arrays)."""
        return {}

    def load_extra_state(self, state: Mapping[str, Any]) -> None:
        pass

    def state_dict(self) -> dict[str, Any]:
        nets = {name: net.state_dict() for name, net in self.networks.items()}
        return {"torch": {"networks": nets, "optimiser": self.optimiser.state_dict()},
                "steps": self.steps, **self.extra_state()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        from rlplay.core.agents import _torch

        blob = state.get("torch")
        if not isinstance(blob, Mapping) or set(blob.get("networks", {})) != set(self.networks):
            raise ValueError(f"no {self.algo} networks in the saved state")
        for name, net in self.networks.items():
            _torch.load_module(net, blob["networks"][name], f"{name} network")
        try:
            self.optimiser.load_state_dict(blob["optimiser"])
        except (ValueError, KeyError, RuntimeError) as exc:
            raise ValueError(f"the saved optimiser state does not fit ({exc.__class__.__name__})") from None
        _torch.set_lr(self.optimiser, self.config.lr)
        self.steps = int(state.get("steps", 0))
        self.load_extra_state(state)


POLICY_SERIES = ("entropy", "approx_kl", "clip_fraction", "explained_variance", "adv_mean", "adv_std",
                 "grad_norm", "loss")


class PolicyAgent(DeepAgent):
    """A softmax policy network ``policy`` (REINFORCE, actor-critic): sample to act, argmax to be greedy.

    With ``with_value`` it also has a state-value network named ``value_name`` (a baseline or a
    critic); both networks share one Adam optimiser.
    """

    value_name: ClassVar[str] = "critic"
    trace_every: ClassVar[int] = 1  # updates between two traced: the trace costs under 1% of the training
    on_policy = True

    def __init__(self, world: World, config: Any, seed: int, *, with_value: bool) -> None:
        super().__init__(world, config, seed)
        from rlplay.core.agents import _torch

        cfg = config
        with _torch.seeded(self.torch_seed):
            # A small last layer starts the policy near uniform.
            self.networks["policy"] = self.network(self.n_actions, out_scale=0.01)
            if with_value:
                self.networks[self.value_name] = self.network(1)
        self._numpy_policy: tuple[Any, Any] = (None, None)  # (the policy network, its numpy forward)
        self.params = [p for net in self.networks.values() for p in net.parameters()]
        self.optimiser = _torch.adam(self.params, cfg.lr)
        self.last_stats: dict[str, Any] = {}
        self.trace = Trace(POLICY_SERIES)
        self.grad_norms: list[float] = []  # this update's gradient steps (PPO has many)
        self.updates_seen = 0

    def descend(self, policy_loss: Any, value_loss: Any, entropy: Any, **stats: Any) -> float:
        """One gradient step on policy loss + value_coef · value loss − entropy_coef · entropy; the loss."""
        from rlplay.core.agents import _torch

        cfg = self.config
        mean_entropy = entropy.mean()
        loss = policy_loss + cfg.value_coef * value_loss
        if cfg.entropy_coef:  # a weight of 0 would add nothing to the loss but a branch to its backward pass
            loss = loss - cfg.entropy_coef * mean_entropy
        tracing = self.tracing()
        norm = _torch.descend(self.optimiser, loss, self.params, cfg.max_grad_norm, measure=tracing)
        if tracing:
            self.grad_norms.append(norm)
        value = float(loss.item())
        self.check_finite(value)
        self.last_stats = {"loss": value, "policy_loss": float(policy_loss.item()), "value_loss": float(value_loss.item()),
                           "entropy": float(mean_entropy.item()), **stats}
        return value

    def data_stats(self, advantages: np.ndarray, values: np.ndarray | None, returns: np.ndarray) -> tuple | None:
        """The internals' numbers of an update's data, for :meth:`trace_update`: (advantages' mean,
        their spread, the critic's explained variance), from the raw advantages, the critic's values
        before the update and the returns it is fitted to (None: no critic); None when this update
        is not traced. PPO asks right after its GAE: numpy is warm then, and after its epochs of
        torch, the same numbers cost three times as much."""
        from rlplay.core.agents.internals import explained_variance, mean_and_var

        if not self.tracing():
            return None
        mean, var = mean_and_var(np.asarray(advantages, dtype=np.float64))
        return mean, var ** 0.5, None if values is None else explained_variance(values, returns)

    def trace_update(self, data: tuple | None, kl_from: tuple | None = None, **more: float | None) -> None:
        """One point per update in the internals' series: ``data`` from :meth:`data_stats`, the
        update's own numbers from ``last_stats`` and ``more``. ``kl_from``: (states, actions,
        log π_old) to measure the update's KL on."""
        norms, self.grad_norms = self.grad_norms, []
        tracing = self.tracing()
        self.updates_seen += 1
        if not tracing or data is None:
            return
        if kl_from is not None:
            more["approx_kl"] = self.approx_kl(*kl_from)
        s = self.last_stats
        adv_mean, adv_std, explained = data
        self.trace.add(entropy=s["entropy"], loss=s["loss"], grad_norm=sum(norms) / len(norms) if norms else None,
                       adv_mean=adv_mean, adv_std=adv_std, explained_variance=explained, **more)

    def tracing(self) -> bool:
        """Whether the update under way goes into the internals trace."""
        return self.record_internals and self.updates_seen % self.trace_every == 0

    def approx_kl(self, x: Any, actions: Any, old_logp: Any) -> float:
        """How far an update moved the policy on its data: KL(π_old ‖ π) ≈ mean[(ρ − 1) − log ρ]."""
        import torch

        from rlplay.core.agents import _torch

        with torch.no_grad():
            log_ratio = _torch.log_probs_and_entropy(self.networks["policy"](x), actions)[0] - old_logp
            return float(((log_ratio.exp() - 1.0) - log_ratio).mean())

    def internals(self) -> Internals:
        s = self.last_stats
        every = f" (1 in {self.trace_every} traced)" if self.trace_every > 1 else ""
        facts = [("updates", f"{self.updates_seen:,}{every}"), ("lr", f"{self.config.lr:.3g}")]
        if s:
            facts.append(("policy loss", f"{s['policy_loss']:.4g}"))
            facts.append(("value loss", f"{s['value_loss']:.4g}"))
        return Internals(self.algo, self.updates_seen, self.trace.frozen(), facts=tuple(facts))

    def state_value(self, obs: Any) -> float | None:
        """V(obs) from the baseline or critic, if the agent has one."""
        return float(self.forward(self.value_name, obs)[0]) if self.value_name in self.networks else None

    def every_state_value(self) -> np.ndarray | None:
        values = self.forward_every_state(self.value_name) if self.value_name in self.networks else None
        return None if values is None else values[:, 0]

    def policy_numpy(self) -> Any:
        """The policy network's numpy forward (acting and evaluating on a box), or None where the
        network has none (a grid's one-hot input, a network of a subclass's own); made anew if a
        subclass has put another network in its place."""
        net = self.networks["policy"]
        held, fast = self._numpy_policy
        if held is not net:
            make = getattr(net, "numpy_forward", None)
            fast = make() if make is not None and not self.codec.discrete else None
            self._numpy_policy = (net, fast)
        return fast

    def logits(self, obs: Any) -> np.ndarray:
        """The policy's logits for one observation (numpy, float32)."""
        fast = self.policy_numpy()
        if fast is None:
            return self.forward("policy", obs)
        return fast(np.asarray(obs, dtype=np.float32).reshape(self.codec.dim))

    def probs(self, obs: Any) -> np.ndarray:
        # The ufuncs' reductions that ndarray.max and .sum call, without their Python layers (once a step).
        logits = self.logits(obs).astype(np.float64)
        e = np.exp(logits - np.maximum.reduce(logits))
        return e / np.add.reduce(e)

    def act(self, obs: Any) -> int:
        p = self.probs(obs)
        # Inverse-CDF sampling from self.rng: reproducible by seed, unlike torch's multinomial.
        at = p.cumsum().searchsorted(self.rng.random() * np.add.reduce(p), side="right")
        return min(int(at), self.n_actions - 1)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.logits(obs)))

    def greedy_batch(self, observations: list[Any]) -> list[int]:
        fast = self.policy_numpy()
        if fast is None:
            return self.forward_batch("policy", observations).argmax(axis=1).tolist()
        rows = np.asarray(observations, dtype=np.float32).reshape(len(observations), self.codec.dim)
        return fast(rows).argmax(axis=1).tolist()

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:  # small tables: all of it
        current: dict[str, Any] = {}
        if obs is not None:
            current["probs"] = tuple(map(float, self.probs(obs)))
            value = self.state_value(obs)
            if value is not None:
                current["value"] = value
        logits = self.forward_every_state("policy")
        values = greedy = None
        if logits is not None:
            greedy = logits.argmax(axis=1)
            # Grids show the critic's V(s) where there is one, else the greedy action's probability.
            values = self.every_state_value()
            if values is None:
                z = np.exp(logits - logits.max(axis=1, keepdims=True))
                values = (z / z.sum(axis=1, keepdims=True)).max(axis=1)
        return AgentView(current=current, values=values, greedy=greedy, stats=dict(self.last_stats),
                         internals=self.internals())
