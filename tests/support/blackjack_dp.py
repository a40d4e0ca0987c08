"""Blackjack by dynamic programming: the exact optimal policy and the exact expected return of
any policy, over an infinite deck with gymnasium's Blackjack-v1 ``sab=True`` rules (Sutton &
Barto's): the dealer draws to 17 (standing on a soft 17), a natural wins +1 unless the dealer
has one too. Observations are gymnasium's: (player sum, dealer's card, usable ace); actions
0 stick, 1 hit. Used by tests/test_book_tabular.py and benchmarks/book_figures.py.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable

CARDS = tuple((card, (4 if card == 10 else 1) / 13) for card in range(1, 11))
STICK, HIT = 0, 1
DECISION_STATES = [(player, dealer, ace) for ace in (0, 1) for player in range(12, 22) for dealer in range(1, 11)]

Policy = Callable[[tuple[int, int, int]], int]


def hand_value(raw: int, ace: bool) -> tuple[int, bool]:
    """(sum, usable ace) of a hand whose cards add to ``raw`` with aces counted 1."""
    usable = ace and raw + 10 <= 21
    return raw + 10 * usable, usable


@lru_cache(maxsize=None)
def dealer_final(raw: int, ace: bool) -> tuple[tuple[int, float], ...]:
    """The dealer's final sum (0: bust) and its probability, from a hand of ``raw`` (aces as 1)."""
    value, _ = hand_value(raw, ace)
    if raw > 21:
        return ((0, 1.0),)
    if value >= 17:
        return ((value, 1.0),)
    out: dict[int, float] = {}
    for card, p in CARDS:
        for final, q in dealer_final(raw + card, ace or card == 1):
            out[final] = out.get(final, 0.0) + p * q
    return tuple(sorted(out.items()))


@lru_cache(maxsize=None)
def stick_value(player: int, dealer: int) -> float:
    """Expected reward of sticking on ``player`` (≤ 21, not a natural) against the dealer's card."""
    return sum(q * ((player > final) - (player < final)) for final, q in dealer_final(dealer, dealer == 1))


Choose = Callable[[tuple[int, int, int], float, Callable[[], float]], float]


def _solver(dealer: int, choose: Choose):
    """Hand values against ``dealer``: ``v(raw, ace)`` where ``choose(obs, stick, hit)`` gives the
    value of the action taken (the max of both, or a policy's), and ``hit(raw, ace)``."""
    memo: dict[tuple[int, bool], float] = {}

    def hit(raw: int, ace: bool) -> float:
        return sum(p * (-1.0 if raw + card > 21 else v(raw + card, ace or card == 1)) for card, p in CARDS)

    def v(raw: int, ace: bool) -> float:
        if (raw, ace) not in memo:
            player, usable = hand_value(raw, ace)
            memo[(raw, ace)] = choose((player, dealer, int(usable)), stick_value(player, dealer), lambda: hit(raw, ace))
        return memo[(raw, ace)]

    return v, hit


def optimal_choice(obs, stick: float, hit: Callable[[], float]) -> float:
    return max(stick, hit())


def action_values(obs: tuple[int, int, int]) -> tuple[float, float]:
    """(stick, hit) under optimal play afterwards, for a non-natural hand with observation ``obs``."""
    player, dealer, usable = obs
    _, hit = _solver(dealer, optimal_choice)
    return stick_value(player, dealer), hit(*((player - 10, True) if usable else (player, False)))


def optimal_policy() -> dict[tuple[int, int, int], int]:
    """The optimal action in each of the 200 decision states (sum 12-21, dealer 1-10, ace or not)."""
    return {obs: STICK if stick >= hit else HIT for obs in DECISION_STATES for stick, hit in [action_values(obs)]}


def expected_return(policy: Policy | None) -> float:
    """Exact expected return of one hand played by ``policy`` (None: optimal play) from the deal."""
    choose: Choose = optimal_choice if policy is None else (lambda obs, stick, hit: stick if policy(obs) == STICK else hit())
    total = 0.0
    for dealer, pd in CARDS:
        v, hit = _solver(dealer, choose)
        dealer_natural = {1: 4 / 13, 10: 1 / 13}.get(dealer, 0.0)  # the hidden card completes A+10
        for c1, p1 in CARDS:
            for c2, p2 in CARDS:
                raw, ace = c1 + c2, 1 in (c1, c2)
                if {c1, c2} == {1, 10}:  # a natural: sticking wins unless the dealer has one too
                    value = choose((21, dealer, 1), 1.0 - dealer_natural, lambda: hit(raw, ace))
                else:
                    value = v(raw, ace)
                total += pd * p1 * p2 * value
    return total
