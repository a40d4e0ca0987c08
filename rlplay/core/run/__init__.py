"""One run: the session (env + agent, stepping) and the snapshots it publishes, greedy episodes,
evaluation while training, ``RunSpec``/``run_training`` (the one configured run every command
uses), metrics, and the saved-agent file format."""
