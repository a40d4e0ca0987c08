"""Saved agents: round trips, atomic writes, and clear errors for files that are not agents."""

from __future__ import annotations

import json
import os
import zipfile

import numpy as np
import pytest

from rlplay.core.errors import AgentFileError
from rlplay.core import paths
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


def _trained(scene="cliff", algo="q-learning", seed=0, episodes=300):
    session = Session(load_scene(scene), algo=algo, seed=seed)
    session.run(episodes=episodes)
    return session


@pytest.mark.parametrize("scene,algo", [("cliff", "q-learning"), ("cliff", "sarsa"), ("gridworld", "expected-sarsa"),
                                        ("frozenlake", "value-iteration")])
def test_save_load_evaluate_round_trip(tmp_path, scene, algo):
    session = _trained(scene, algo)
    session.set_hyperparameter("epsilon", 0.05)
    session.run(episodes=1)
    path = tmp_path / "agent.rlplay"
    session.save(str(path))
    loaded = Session.load(str(path))
    assert loaded.algo == algo and loaded.scene.name == scene and loaded.seed == session.seed
    assert loaded.hyperparameters() == session.hyperparameters()
    assert loaded.hyperparameters()["epsilon"] == 0.05
    for key, value in session.agent.state_dict().items():
        saved = loaded.agent.state_dict()[key]
        if isinstance(value, np.ndarray):
            assert saved.tobytes() == value.tobytes()
        else:
            assert saved == value
    assert loaded.evaluate(20, seed=1) == session.evaluate(20, seed=1)


def test_a_loaded_agent_is_the_learned_one_not_a_fresh_one(tmp_path):
    session = _trained()
    path = tmp_path / "cliff.rlplay"
    session.save(str(path))
    loaded = Session.load(str(path))
    assert loaded.evaluate(1) == [-13.0]
    assert Session(load_scene("cliff"), algo="q-learning", seed=0).evaluate(1) != [-13.0]


def test_a_saved_agent_loads_without_the_scene_file(tmp_path):
    scene_file = tmp_path / "room.toml"
    scene_file.write_text('title = "Room"\ndescription = "d"\n[env]\nkind = "grid"\nstep_reward = -1.0\n'
                          'map = """\nS..\n.#.\n..G\n"""\n[agent]\nalgo = "q-learning"\nalpha = 0.5\n')
    session = Session(load_scene(str(scene_file)), seed=0)
    session.run(episodes=100)
    path = tmp_path / "room.rlplay"
    session.save(str(path))
    scene_file.unlink()
    loaded = Session.load(str(path))
    assert loaded.evaluate(1) == session.evaluate(1) == [-4.0]


def _leftovers(folder):
    return [p.name for p in folder.iterdir() if p.name.endswith(".tmp")]


def test_save_replaces_an_existing_file_whole_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / "agent.rlplay"
    path.write_bytes(b"x" * 1_000_000)  # bigger than any save: leftovers would show
    session = _trained(episodes=20)
    session.save(str(path))
    assert _leftovers(tmp_path) == []
    assert zipfile.is_zipfile(path) and b"x" * 100 not in path.read_bytes()
    assert Session.load(str(path)).agent.q == session.agent.q


@pytest.mark.parametrize("failing", ["replace", "fsync"])
def test_a_failed_save_keeps_the_old_file(tmp_path, monkeypatch, failing):
    path = tmp_path / "agent.rlplay"
    old = _trained(episodes=20)
    old.save(str(path))
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(paths.os, failing, boom)  # where agent files are written
    newer = _trained(episodes=200)
    with pytest.raises((OSError, AgentFileError)):  # either, as long as it is not silent
        newer.save(str(path))
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert _leftovers(tmp_path) == []
    assert Session.load(str(path)).agent.q == old.agent.q


def _zip(path, files: dict[str, bytes]):
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in files.items():
            zf.writestr(name, data)
    return path


def _check_error(path, *words):
    with pytest.raises(AgentFileError) as info:
        Session.load(str(path))
    message = str(info.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    for word in words:
        assert word in message
    return message


def test_random_bytes_are_refused(tmp_path):
    path = tmp_path / "noise.rlplay"
    path.write_bytes(np.random.default_rng(0).bytes(4096))
    _check_error(path, "corrupt")


def test_truncated_file_is_refused(tmp_path):
    good = tmp_path / "good.rlplay"
    _trained(episodes=20).save(str(good))
    data = good.read_bytes()
    for size in (len(data) // 2, len(data) - 30, 10):
        path = tmp_path / f"cut{size}.rlplay"
        path.write_bytes(data[:size])
        _check_error(path)


def test_foreign_zip_is_refused(tmp_path):
    path = _zip(tmp_path / "photos.zip", {"holiday.txt": b"sunny"})
    _check_error(path, "no meta.json")


def test_wrong_format_tag_is_refused(tmp_path):
    path = _zip(tmp_path / "other.rlplay", {"meta.json": json.dumps({"format": "someone-else", "version": 1}).encode()})
    _check_error(path, "not an rlplay agent file", "someone-else")


def test_wrong_version_is_refused(tmp_path):
    path = _zip(tmp_path / "future.rlplay", {"meta.json": json.dumps({"format": "rlplay-agent", "version": 99}).encode()})
    _check_error(path, "version", "99")


def test_missing_file_is_refused(tmp_path):
    _check_error(tmp_path / "nowhere.rlplay", "no such file")


def test_a_directory_is_refused(tmp_path):
    _check_error(tmp_path)


@pytest.mark.parametrize("damage", ["bad-json", "no-arrays", "no-scene", "pickled-array", "wrong-shape", "bad-scene"])
def test_damaged_agent_files_are_refused(tmp_path, damage):
    good = tmp_path / "good.rlplay"
    _trained(episodes=20).save(str(good))
    with zipfile.ZipFile(good) as zf:
        files = {name: zf.read(name) for name in zf.namelist()}
    meta = json.loads(files["meta.json"])
    if damage == "bad-json":
        files["meta.json"] = b"{not json"
    elif damage == "no-arrays":
        del files["arrays.npz"]
    elif damage == "no-scene":
        del meta["scene"]
    elif damage == "pickled-array":
        import io

        buf = io.BytesIO()
        np.savez(buf, q_table=np.array([{"evil": 1}], dtype=object))
        files["arrays.npz"] = buf.getvalue()
    elif damage == "wrong-shape":
        meta["scene"]["text"] = load_scene("gridworld").text  # 24 states, the Q-table has 48
    elif damage == "bad-scene":
        meta["scene"]["text"] = "title = "
    if damage in ("no-scene", "wrong-shape", "bad-scene"):
        files["meta.json"] = json.dumps(meta).encode()
    path = _zip(tmp_path / f"{damage}.rlplay", files)
    _check_error(path)


def test_saved_file_holds_what_the_issue_lists(tmp_path):
    session = _trained(episodes=20)
    path = tmp_path / "agent.rlplay"
    session.save(str(path))
    with zipfile.ZipFile(path) as zf:
        meta = json.loads(zf.read("meta.json"))
    assert meta["format"] == "rlplay-agent" and meta["algo"] == "q-learning"
    assert meta["hyperparameters"] == session.hyperparameters()
    assert meta["scene"]["name"] == "cliff" and meta["scene"]["text"] == load_scene("cliff").text
    assert meta["counters"] == {"episodes": 20, "steps": session.total_steps}
    assert os.path.getsize(path) > 0
