"""One grading: every check for the reference, in the order a learner should fix them."""

from __future__ import annotations

from rlplay.core import agents
from rlplay.core.grade.checks import Check, epsilon_check, td_checks
from rlplay.core.grade.reference import TARGETS
from rlplay.core.grade.sweeps import monte_carlo_checks, sweep_checks
from rlplay.core.grade.trained import TRAINING, policy_check, same_seed_check, save_load_check, values_check


def grade(name: str, reference: str, seed: int = 0) -> list[Check]:
    """Run ``name`` (any algorithm name: a file, a module, a built-in) through ``reference``'s checks.
    RlplayError (one line) if ``name`` cannot be loaded at all."""
    cls = agents.agent_class(name)
    if reference in TARGETS:
        checks = td_checks(cls, reference) + [epsilon_check(cls)]
    elif reference == "monte-carlo":
        checks = monte_carlo_checks(cls) + [epsilon_check(cls)]
    else:
        checks = sweep_checks(cls, reference)
    trainings = TRAINING[reference]
    if reference == "policy-evaluation":
        checks += [values_check(name, t) for t in trainings]
    else:
        checks += [policy_check(name, reference, t, seed) for t in trainings]
    return checks + [same_seed_check(name, trainings[0]), save_load_check(name, trainings[0])]
