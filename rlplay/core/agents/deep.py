"""What the deep agents share: common settings, observation encoding, live lr, NaN checks, saving.

No torch import here: the registry imports agent modules to read their Config while validating
scenes. torch comes in through :mod:`rlplay.core.agents._torch` when an agent is built.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, World
from rlplay.core.errors import HyperparameterError
from rlplay.core.params import hp


@dataclass(frozen=True)
class DeepConfig:
    """Settings every deep agent has."""

    lr: float = hp(1e-3, "Learning rate of the Adam optimiser.", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    gamma: float = hp(0.99, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    hidden_units: int = hp(64, "Units in each hidden layer of the network(s).", low=1, high=4096, live=False)
    hidden_layers: int = hp(2, "Number of hidden layers of the network(s).", low=0, high=8, live=False)
    threads: int = hp(1, "Threads torch may use (one is as fast as two for these small networks).", low=1, high=64, live=False)

    def check(self) -> None:
        """Cross-field rules; subclasses add theirs."""


def require(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise HyperparameterError(name, message)


class DeepAgent(Agent):
    """An agent with torch networks. Subclasses build ``self.networks`` and ``self.optimiser``."""

    tabular = False  # continuous observations go to the network as they are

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

    # --- hyperparameters -------------------------------------------------------------------
    def config_changed(self, name: str) -> None:
        if name == "lr":
            from rlplay.core.agents import _torch

            _torch.set_lr(self.optimiser, self.config.lr)

    # --- helpers for subclasses ------------------------------------------------------------
    def check_finite(self, loss: float) -> None:
        from rlplay.core.agents import _torch

        _torch.check_finite(self.algo, self.steps, loss, self.networks.values())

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


class PolicyAgent(DeepAgent):
    """A softmax policy network ``policy`` (REINFORCE, actor-critic): sample to act, argmax to be greedy.

    With ``with_value`` it also has a state-value network named ``value_name`` (a baseline or a
    critic); both networks share one Adam optimiser.
    """

    value_name: ClassVar[str] = "critic"

    def __init__(self, world: World, config: Any, seed: int, *, with_value: bool) -> None:
        super().__init__(world, config, seed)
        from rlplay.core.agents import _torch

        cfg = config
        with _torch.seeded(self.torch_seed):
            # A small last layer starts the policy near uniform.
            self.networks["policy"] = _torch.mlp(self.codec.dim, cfg.hidden_units, cfg.hidden_layers, self.n_actions, out_scale=0.01)
            if with_value:
                self.networks[self.value_name] = _torch.mlp(self.codec.dim, cfg.hidden_units, cfg.hidden_layers, 1)
        self.params = [p for net in self.networks.values() for p in net.parameters()]
        self.optimiser = _torch.adam(self.params, cfg.lr)
        self.last_stats: dict[str, Any] = {}

    def descend(self, policy_loss: Any, value_loss: Any, entropy: Any, **stats: Any) -> float:
        """One gradient step on policy loss + value_coef · value loss − entropy_coef · entropy; the loss."""
        from rlplay.core.agents import _torch

        cfg = self.config
        loss = policy_loss + cfg.value_coef * value_loss - cfg.entropy_coef * entropy.mean()
        _torch.descend(self.optimiser, loss, self.params, cfg.max_grad_norm)
        value = float(loss.item())
        self.check_finite(value)
        self.last_stats = {"loss": value, "policy_loss": float(policy_loss.item()), "value_loss": float(value_loss.item()),
                           "entropy": float(entropy.mean().item()), **stats}
        return value

    def state_value(self, obs: Any) -> float | None:
        """V(obs) from the baseline or critic, if the agent has one."""
        return float(self.forward(self.value_name, obs)[0]) if self.value_name in self.networks else None

    def every_state_value(self) -> np.ndarray | None:
        values = self.forward_every_state(self.value_name) if self.value_name in self.networks else None
        return None if values is None else values[:, 0]

    def probs(self, obs: Any) -> np.ndarray:
        logits = self.forward("policy", obs).astype(np.float64)
        e = np.exp(logits - logits.max())
        return e / e.sum()

    def act(self, obs: Any) -> int:
        p = self.probs(obs)
        # Inverse-CDF sampling from self.rng: reproducible by seed, unlike torch's multinomial.
        return min(int(np.searchsorted(np.cumsum(p), self.rng.random() * p.sum(), side="right")), self.n_actions - 1)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.forward("policy", obs)))

    def greedy_batch(self, observations: list[Any]) -> list[int]:
        return self.forward_batch("policy", observations).argmax(axis=1).tolist()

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
        return AgentView(current=current, values=values, greedy=greedy, stats=dict(self.last_stats))
