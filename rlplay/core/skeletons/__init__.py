"""What ``rlplay new-agent KIND FILE.py`` writes: commented agents that run as written."""

from __future__ import annotations

from importlib import resources

KINDS = ("tabular", "deep")


def skeleton(kind: str) -> str:
    """The text of the ``kind`` skeleton (a Python file of this package)."""
    return resources.files(__package__).joinpath(f"{kind}_agent.py").read_text(encoding="utf-8")
