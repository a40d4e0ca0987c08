"""Which view draws a gymnasium world: the playground's choice, and what ``rlplay record`` draws."""

from __future__ import annotations

from typing import Any

from textual.widget import Widget

from rlplay.core.envs.labels import observation_labels
from rlplay.tui.widgets.approx_views import approx_view
from rlplay.tui.widgets.blackjack_view import BlackjackView
from rlplay.tui.widgets.book_views import book_view
from rlplay.tui.widgets.gym_views import AnsiView, CartPoleView, ObservationView, TupleStateView


def gym_view(scene: Any, env: Any) -> Widget:
    """CartPole's cart, a function-approximation world's drawing, a Tuple state's parts, one of
    the book's small worlds, an env's own text rendering, or else the observation's numbers."""
    if scene.env.id.startswith("CartPole"):
        return CartPoleView(id="cartpole")
    if (drawing := approx_view(scene)) is not None:
        return drawing
    if hasattr(env, "codec") and scene.env.id.startswith("Blackjack"):
        return BlackjackView(scene.env.id, env.codec, id="book")  # Figure 5.2's policy maps
    if hasattr(env, "codec"):
        return TupleStateView(scene.env.id, env.codec, id="tuple-state")
    if (book := book_view(scene)) is not None:  # the book's small worlds: bandit arms, V(s), a policy map
        return book
    ansi = AnsiView.make(scene)
    if ansi is not None:
        return AnsiView(ansi, id="ansi")
    return ObservationView(observation_labels(scene.env.id), id="observation")
