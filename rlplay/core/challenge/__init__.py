"""Challenges: the targets a scene's ``[challenge]`` table sets (its format is part of the scene's,
``rlplay.core.world.challenge``), checked against the exact optimum (planning targets) or a learned
greedy path over seeds (learning targets) in ``check``; which ones this user has met in ``progress``."""
