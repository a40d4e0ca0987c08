"""The torch side of the deep agents: networks, optimisers, observation encoding, NaN checks.

Only agent constructors import this module, so listing scenes, validating them and training a
tabular agent never import torch.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any, Iterable, Iterator

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from rlplay.core.errors import DivergenceError


def setup(threads: int) -> None:
    """One thread is as fast as two for these small networks and far steadier beside a UI."""
    torch.set_num_threads(threads)
    # Denormal floats appear as weights shrink and cost ~14% of an update when computed exactly.
    torch.set_flush_denormal(True)


@contextlib.contextmanager
def seeded(seed: int) -> Iterator[None]:
    """Initialise networks from ``seed`` without disturbing torch's global generator for others."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        yield


ACTIVATIONS = {"relu": (nn.ReLU, torch.relu, lambda x: np.maximum(x, 0.0)), "tanh": (nn.Tanh, torch.tanh, np.tanh)}


class MLP(nn.Sequential):
    """An nn.Sequential of Linear and activation layers (the same layers, saved under the same keys)
    whose forward calls the layers' functions directly: the same operations in the same order, so
    the same numbers, without a module call per layer (most of a small network's forward on CPU).
    Calling it is its forward: no hooks are ever set on these networks, and looking for them
    was a tenth of acting's cost."""

    activation = "relu"

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        linear, act = nn.functional.linear, ACTIVATIONS[self.activation][1]
        for layer in self._modules.values():
            p = layer._parameters  # a Linear's weight and bias (an activation has none), without Module.__getattr__
            x = linear(x, p["weight"], p["bias"]) if p else act(x)
        return x

    __call__ = forward

    def numpy_forward(self) -> "NumpyForward":
        """This network's forward in numpy, on its own weights (views: always the current ones)."""
        return NumpyForward(self)


class NumpyForward:
    """An MLP's forward computed by numpy on views of its parameters, for acting and evaluating.

    A batch of one through torch is mostly per-operation overhead: acting on CartPole took 18 µs
    a step through torch, 11 through numpy (PPO). The views share memory
    with the parameters, which the optimiser changes in place, so they never go stale; whoever
    replaces a parameter tensor (a new network) makes a new NumpyForward. float32 as torch, but a
    different matrix kernel: the outputs agree to about 1e-7, not bit for bit."""

    def __init__(self, net: MLP) -> None:
        linears = [m for m in net if isinstance(m, nn.Linear)]
        self.layers = [(m.weight.detach().numpy().T, m.bias.detach().numpy()) for m in linears]
        self.act = ACTIVATIONS[net.activation][2]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Outputs for float32 inputs: one row (n_in,) or rows (n, n_in)."""
        last = len(self.layers) - 1
        for i, (w_t, b) in enumerate(self.layers):
            x = x @ w_t + b
            if i < last:
                x = self.act(x)
        return x


def mlp(n_in: int, units: int, layers: int, n_out: int, out_scale: float = 1.0, activation: str = "relu",
        init: str = "torch") -> MLP:
    """``layers`` hidden layers of ``units`` each, then a linear output layer.

    ``init``: "torch" (PyTorch's default), the output layer's weights then scaled by ``out_scale``;
    or "orthogonal", as SB3's and CleanRL's PPO: orthogonal weights of gain √2 in the hidden layers
    and ``out_scale`` in the output layer (0.01 starts a policy near uniform), biases 0."""
    mods: list[nn.Module] = []
    width = n_in
    for _ in range(layers):
        mods += [nn.Linear(width, units), ACTIVATIONS[activation][0]()]
        width = units
    head = nn.Linear(width, n_out)
    mods.append(head)
    with torch.no_grad():
        if init == "orthogonal":
            for m in mods:
                if isinstance(m, nn.Linear):
                    nn.init.orthogonal_(m.weight, out_scale if m is head else math.sqrt(2))
                    m.bias.zero_()
        elif out_scale != 1.0:
            # A small last layer starts a policy near uniform (and a critic near zero).
            head.weight.mul_(out_scale)
            head.bias.zero_()
    net = MLP(*mods)
    net.activation = activation
    return net


def adam(params: Iterable[nn.Parameter], lr: float) -> torch.optim.Adam:
    # The fused kernel does the whole update in one pass: about 23% faster on a DQN-sized net.
    params = list(params)
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except (RuntimeError, TypeError):
        return torch.optim.Adam(params, lr=lr)


def set_lr(optimiser: torch.optim.Optimizer, lr: float) -> None:
    """A new learning rate in place: Adam's moment estimates are kept."""
    for group in optimiser.param_groups:
        group["lr"] = lr


def check_finite(algo: str, step: int, loss: float, modules: Iterable[nn.Module],
                 params: list[torch.Tensor] | None = None) -> None:
    """Stop a run whose loss or parameters went NaN or inf, naming the step. ``params``: the
    modules' parameters, if the caller keeps the list (listing them is most of the check's cost)."""
    if not math.isfinite(loss):
        raise DivergenceError(f"{algo} diverged at step {step}: the loss is {loss} (try a smaller lr)")
    modules = list(modules)
    if params is None:
        params = [p for module in modules for p in module.parameters()]
    # One check for all: a norm is NaN or inf where its tensor holds one (or, finite, overflows:
    # then the exact check below finds nothing). The parameter is named only on a failure.
    with torch.no_grad():
        if not params or bool(torch.isfinite(torch.stack(torch._foreach_norm(params))).all()):
            return
    for module in modules:
        for name, p in module.named_parameters():
            if not bool(torch.isfinite(p).all()):
                raise DivergenceError(f"{algo} diverged at step {step}: parameter {name} holds NaN or inf (try a smaller lr)")


class ObsCodec:
    """Observations as network input: one-hot for discrete spaces (grids), flat floats for boxes.

    ``raw`` is what a replay memory stores (a state index or a float vector), ``batch`` turns many
    raw observations into one input tensor.
    """

    def __init__(self, space: gym.Space) -> None:
        self.discrete = isinstance(space, gym.spaces.Discrete)
        if self.discrete:
            self.dim = int(space.n)
            self.raw_shape: tuple[int, ...] = ()
            self.raw_dtype: Any = np.int64
            self._eye = torch.eye(self.dim)
        elif isinstance(space, gym.spaces.Box):
            self.dim = int(np.prod(space.shape))
            self.raw_shape, self.raw_dtype = (self.dim,), np.float32
        else:
            raise ValueError(f"deep agents need a Discrete or Box observation space, not {type(space).__name__}")

    def raw(self, obs: Any) -> Any:
        return int(obs) if self.discrete else np.asarray(obs, dtype=np.float32).reshape(self.dim)

    def one(self, obs: Any) -> torch.Tensor:
        """A batch of one observation."""
        if self.discrete:
            return self._eye[int(obs)].unsqueeze(0)
        return torch.from_numpy(np.asarray(obs, dtype=np.float32).reshape(1, self.dim))

    def batch(self, raw: np.ndarray) -> torch.Tensor:
        if self.discrete:
            return self._eye[torch.from_numpy(np.asarray(raw, dtype=np.int64))]
        return torch.from_numpy(np.ascontiguousarray(raw, dtype=np.float32))

    def every_state(self) -> torch.Tensor | None:
        """All states at once (grids), for value and arrow maps; None for continuous worlds."""
        return self._eye if self.discrete else None


def load_module(module: nn.Module, state: Any, what: str) -> None:
    """``load_state_dict`` with a ValueError a person can read when the shapes do not fit."""
    try:
        module.load_state_dict(state)
    except (RuntimeError, KeyError, TypeError) as exc:
        first = str(exc).strip().splitlines()[-1].strip() if str(exc).strip() else exc.__class__.__name__
        raise ValueError(f"the saved {what} does not fit this world or network size ({first})") from None


def log_probs_and_entropy(logits: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """log π(a|s) of the actions taken, and the policy's entropy, per row of ``logits``."""
    logp_all = torch.log_softmax(logits, dim=1)
    logp = logp_all.gather(1, actions.unsqueeze(1)).squeeze(1)
    entropy = -(logp_all.exp() * logp_all).sum(dim=1)
    return logp, entropy


def descend(optimiser: torch.optim.Optimizer, loss: torch.Tensor, params: list[nn.Parameter], max_grad_norm: float,
            measure: bool = True) -> float | None:
    """One gradient step on ``loss``, its gradient norm clipped when ``max_grad_norm`` > 0; the norm
    before clipping (clipping computes it anyway; without, only when ``measure``).

    The clipping is ``nn.utils.clip_grad_norm_``'s own arithmetic on CPU tensors (the same numbers)
    without its grouping by device: on these small networks its Python cost was a tenth of a step."""
    for group in optimiser.param_groups:  # zero_grad(set_to_none=True)
        for p in group["params"]:
            p.grad = None
    loss.backward()
    norm = None
    if max_grad_norm > 0 or measure:
        with torch.no_grad():
            grads = [p.grad for p in params if p.grad is not None]
            if grads:
                norm = torch.linalg.vector_norm(torch.stack(torch._foreach_norm(grads, 2.0)), 2.0)
                if max_grad_norm > 0:  # max_norm / (norm + 1e-6) as Tensor.__rdiv__ computes it, without its wrappers
                    coef = (norm + 1e-6).reciprocal() * float(max_grad_norm)
                    torch._foreach_mul_(grads, torch.clamp(coef, max=1.0))
            else:
                norm = torch.tensor(0.0)
    adam_step(optimiser)
    return None if norm is None else float(norm)


def adam_step(optimiser: torch.optim.Optimizer) -> None:
    """``optimiser.step()``; for the fused Adam that :func:`adam` makes, once every parameter has
    its state, torch's own fused kernel called on the same tensors with the same settings, as
    ``Adam.step`` calls it (the same numbers), without its Python layers (a tenth of a DQN step)."""
    groups = optimiser.param_groups
    group = groups[0]
    if (type(optimiser) is not torch.optim.Adam or len(groups) != 1 or not group["fused"] or group["amsgrad"]
            or group["maximize"] or group["capturable"] or group["differentiable"] or group["decoupled_weight_decay"]
            or getattr(optimiser, "grad_scale", None) is not None or getattr(optimiser, "found_inf", None) is not None):
        optimiser.step()
        return
    params = group["params"]
    grads = [p.grad for p in params]
    if not params or any(g is None for g in grads):  # (these agents' losses reach every parameter)
        optimiser.step()
        return
    # The state's tensors, listed once: they change only in place, until load_state_dict makes a new state.
    lists = optimiser.__dict__.get("_fused_lists")
    if lists is None or lists[0] is not optimiser.state:
        states = [optimiser.state.get(p) for p in params]
        if not all(states):  # the first step makes the state
            optimiser.step()
            return
        lists = (optimiser.state, [s["step"] for s in states], [s["exp_avg"] for s in states], [s["exp_avg_sq"] for s in states])
        optimiser.__dict__["_fused_lists"] = lists
    _, steps, exp_avgs, exp_avg_sqs = lists
    beta1, beta2 = group["betas"]
    torch._foreach_add_(steps, 1)
    torch._fused_adam_(params, grads, exp_avgs, exp_avg_sqs, [], steps, amsgrad=False, lr=group["lr"], beta1=beta1, beta2=beta2,
                       weight_decay=group["weight_decay"], eps=group["eps"], maximize=False, grad_scale=None, found_inf=None)
