"""rlplay: a reinforcement-learning playground in the terminal."""

__version__ = "0.1.0"


def _register() -> None:
    from rlplay.core.envs import register

    register()


_register()
