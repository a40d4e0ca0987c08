"""``rlplay grade``: a learner's agent checked against a reference algorithm, CS188-autograder style.

Each check is exact where the book's arithmetic is exact: an update on a fixed transition must
equal the reference's to 1e-9, the trained greedy policy must be optimal in every reachable
state by the exact optimum of :mod:`rlplay.core.optimum`. The references are the arithmetic
written out here (:mod:`.updates`), not rlplay's own agents, so the built-ins are graded too.
Nothing heavy is imported here: the parser reads ``REFERENCES``.
"""

from __future__ import annotations

REFERENCES = ("q-learning", "sarsa", "expected-sarsa", "value-iteration", "policy-evaluation", "monte-carlo")
