"""One run: the session (env + agent, stepping, snapshots), greedy evaluation, evaluation while
training, ``RunSpec``/``run_training`` (the one configured run every command uses), metrics, and the
saved-agent file format."""
