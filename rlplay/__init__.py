"""rlplay: a reinforcement-learning playground in the terminal."""

__version__ = "0.1.0"


def _register() -> None:
    # rlplay/GridWorld-v0 for gymnasium.make, registered once gymnasium is imported (not here: numpy)
    from rlplay.registration import register_on_first_use

    register_on_first_use()


_register()
