"""torch is imported only when a deep agent is built: tabular runs and scene listing never pay for it."""

from __future__ import annotations

import subprocess
import sys
import textwrap

TABULAR_PATHS = textwrap.dedent("""
    import sys
    import rlplay
    from rlplay.core import agents
    from rlplay.core.world.scenes import bundled_names, load_scene
    from rlplay.core.run.session import Session

    # What `rlplay scenes` and `rlplay check` do: load and validate every bundled scene,
    # deep presets included (their Config is read, their agent is not built).
    rows = [(n, load_scene(n).title, load_scene(n).algo) for n in bundled_names()]
    assert any(algo == "dqn" for _, _, algo in rows), rows
    assert {"dqn", "reinforce", "actor-critic"} <= set(agents.ALGORITHMS)
    for algo in ("dqn", "reinforce", "actor-critic"):
        agents.make_config(algo, {})
    session = Session(load_scene("cliff"), algo="q-learning", seed=0)
    session.run(episodes=30)
    session.evaluate(2)
    session.save(sys.argv[1])
    Session.load(sys.argv[1]).evaluate(1)
    print("torch" in sys.modules)
""")


def test_tabular_paths_never_import_torch(tmp_path):
    out = subprocess.run([sys.executable, "-c", TABULAR_PATHS, str(tmp_path / "q.rlplay")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_building_a_deep_agent_does_import_torch():
    # The check above would pass vacuously if the probe could not see torch at all.
    code = ("import sys; from rlplay.core.world.scenes import load_scene; from rlplay.core.run.session import Session; "
            "Session(load_scene('cartpole'), seed=0); built = 'torch' in sys.modules; "
            "import torch; print(built, torch.get_num_threads())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "1"]
