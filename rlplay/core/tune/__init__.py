"""`rlplay tune`: Optuna studies over a scene's settings, each trial trained through ``run_training``."""
