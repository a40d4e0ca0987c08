"""Which challenge targets this user has met: one JSON file in the user's data folder
(platformdirs; ``RLPLAY_DATA_DIR`` moves it, for tests), never inside the project."""

from __future__ import annotations

import json
import os
from pathlib import Path

from rlplay.core.paths import write_atomic


def progress_file() -> Path:
    folder = os.environ.get("RLPLAY_DATA_DIR")
    if not folder:
        import platformdirs

        folder = platformdirs.user_data_dir("rlplay", appauthor=False)
    return Path(folder) / "challenges.json"


def met_targets() -> dict[str, list[str]]:
    """Scene name → the targets met there (an unreadable file counts as none met)."""
    try:
        data = json.loads(progress_file().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {str(k): [str(t) for t in v] for k, v in data.items() if isinstance(v, list)}


def record_met(scene: str, targets: list[str]) -> None:
    """Add these targets to what this user has met (kept sorted, so the file is stable)."""
    if not targets:
        return
    data = met_targets()
    data[scene] = sorted(set(data.get(scene, [])) | set(targets))
    path = progress_file()
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(data, indent=1, sort_keys=True) + "\n")
