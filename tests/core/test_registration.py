"""`import rlplay` imports neither gymnasium nor numpy, and `gymnasium.make("rlplay/GridWorld-v0")`
still works as the README says: rlplay before gymnasium, gymnasium before rlplay, and gymnasium's
own `module:` form with rlplay not imported at all. Each in a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys

import pytest

MAKE = "env = gymnasium.make({id!r}, scene='cliff'); env.reset(seed=0); print(env.spec.id, len(env.unwrapped.P))"


def fresh(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_import_rlplay_imports_neither_gymnasium_nor_numpy():
    assert fresh("import sys, rlplay, rlplay.cli; print([m for m in ('numpy', 'gymnasium') if m in sys.modules])") == "[]"


@pytest.mark.parametrize("imports, env_id", [
    ("import rlplay, gymnasium", "rlplay/GridWorld-v0"),  # the README's form
    ("import gymnasium, rlplay", "rlplay/GridWorld-v0"),
    ("import gymnasium", "rlplay:rlplay/GridWorld-v0"),  # gymnasium imports rlplay itself
    ("import rlplay; from gymnasium import spaces; import gymnasium", "rlplay/GridWorld-v0"),  # a submodule first
])
def test_gymnasium_make_works_in_a_fresh_interpreter(imports, env_id):
    assert fresh(f"{imports}\n" + MAKE.format(id=env_id)) == "rlplay/GridWorld-v0 48"


def test_rlplay_core_importing_gymnasium_first_is_no_cycle():
    """rlplay.core.envs imports gymnasium itself: the registration on gymnasium's import must not
    import it back half-initialised (benchmarks and workers import it before anything else)."""
    assert fresh("import rlplay.core.envs, gymnasium\n" + MAKE.format(id="rlplay/GridWorld-v0")) == "rlplay/GridWorld-v0 48"
