"""What an env's numbers mean, in words for people: observation parts, action names, state names.

gymnasium documents most of this only in prose; these tables write it down once, for every
front end (no UI import here: the core stays free of any).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from rlplay.core.envs.gridworld import GridWorld

if TYPE_CHECKING:
    from rlplay.core.run.session import Session

OBS_LABELS = {  # gymnasium documents what each number is; these are its names
    "Acrobot": ("cos θ1", "sin θ1", "cos θ2", "sin θ2", "θ̇1", "θ̇2"),
    "MountainCar": ("position", "velocity"),
    "LunarLander": ("x", "y", "ẋ", "ẏ", "angle", "ang. vel.", "left leg", "right leg"),
}

# gymnasium envs name their actions only in their docs.
KNOWN_ACTIONS = {"CartPole": ("left", "right"), "MountainCar": ("left", "none", "right"), "Acrobot": ("-1", "0", "+1"),
                 "Taxi": ("south", "north", "east", "west", "pickup", "dropoff"),
                 "FrozenLake": ("left", "down", "right", "up"), "CliffWalking": ("up", "right", "down", "left"),
                 "Blackjack": ("stick", "hit")}


def observation_labels(env_id: str) -> tuple[str, ...]:
    """The names of an observation's numbers, by env id ("MountainCar-v0"); () if unknown."""
    return OBS_LABELS.get(env_id.split("-")[0], ())


def action_names(session: Session) -> tuple[str, ...]:
    """The session's action names: the env's own, or the ones its docs give."""
    names = session.world.action_names
    env_id = getattr(session.scene.env, "id", "")
    for prefix, known in KNOWN_ACTIONS.items():
        if env_id.startswith(prefix) and len(known) == len(names):
            return known
    return names


def _card(value: int) -> str:
    return "A" if value == 1 else str(value)


def blackjack_parts(parts: Sequence[int]) -> str:
    player, dealer, ace = parts
    return f"player {player} · dealer {_card(dealer)} · {'usable ace' if ace else 'no usable ace'}"


def blackjack_short(parts: Sequence[int]) -> str:
    player, dealer, ace = parts
    return f"{player} v {_card(dealer)}{' ace' if ace else ''}"


# How the parts of a Tuple observation read, by env id prefix: (in full, in a table row).
TUPLE_TEXT = {"Blackjack": (blackjack_parts, blackjack_short)}


def tuple_text(env_id: str, codec: Any, short: bool = False) -> Callable[[Any], str]:
    """A function from a flattened state index to its parts as text."""
    for prefix, (full, brief) in TUPLE_TEXT.items():
        if env_id.startswith(prefix):
            named = brief if short else full
            return lambda s: named(codec.parts(s))
    joiner = " " if short else " · "
    return lambda s: joiner.join(f"obs[{i}] {v}" for i, v in enumerate(codec.parts(s)))


def state_labeller(session: Session) -> Callable[[Any], str]:
    """How a state is named on screen: (row,col) on grids, the bin index or numbers otherwise."""
    env = session.env
    if isinstance(env, GridWorld):
        ncols = env.ncols
        return lambda s: f"{int(s) // ncols},{int(s) % ncols}"
    if hasattr(env, "codec"):  # a Tuple observation flattened for a tabular agent: its parts
        return tuple_text(session.scene.env.id, env.codec, short=True)

    def label(s: Any) -> str:
        if isinstance(s, np.ndarray):
            return "[" + " ".join(f"{v:+.2f}" for v in np.ravel(s)[:4]) + ("…]" if s.size > 4 else "]")
        return str(s)
    return label
