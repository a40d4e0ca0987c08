"""Challenges: targets written in a scene's ``[challenge]`` table, checked against the exact
optimum (planning targets) or a learned greedy path over seeds (learning targets)."""
