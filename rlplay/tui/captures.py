"""The playground's captures: the screen as SVG with the reward plot's data as CSV (``f``), and the
next episode as an asciinema cast (``R``), written next to the scene (a bundled scene: here).

The screen is Textual's own screenshot; the CSV is the plot's points (episode, mean return of
the episodes in that point, and the greedy evaluations). The cast takes the screen as drawn each
time a new snapshot is shown, from the start of the next episode to its end: the UI only
records what it draws, it never plays or trains.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

from rlplay.core.run.recording import Screen, cast_text
from rlplay.core.paths import write_atomic
from rlplay.tui.recorder import screen_runs

MAX_FRAMES = 5000  # a never-ending episode stops recording here


def folder_for(scene: Any) -> Path:
    source = Path(scene.source)
    return source.parent if source.suffix == ".toml" and source.is_file() else Path(".")


def free_name(folder: Path, stem: str, suffix: str) -> Path:
    n = 1
    while (path := folder / f"{stem}-{n}{suffix}").exists():
        n += 1
    return path


def plot_csv(snap: Any) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["kind", "episode", "mean_return"])
    for episode, mean in zip(*snap.history):
        writer.writerow(["training", episode, mean])
    for episode, mean in zip(*snap.evaluations):
        writer.writerow(["evaluation", episode, mean])
    return buffer.getvalue()


def save_screen(screen: Any) -> tuple[Path, Path] | None:
    """The screen as SVG and the plot's data as CSV, under one free name, said in a notification."""
    session, app = screen.session, screen.app
    svg = free_name(folder_for(session.scene), f"{session.scene.name}-screen", ".svg")
    data = svg.with_suffix(".csv")
    try:
        write_atomic(svg, app.export_screenshot())
        write_atomic(data, plot_csv(session.snapshot))
    except OSError as exc:
        app.notify(f"cannot write {svg.parent}: {exc.strerror}", severity="error", timeout=8)
        return None
    app.notify(f"screen: {where(svg)}, plot data: {where(data)}", timeout=6)
    return svg, data


class EpisodeCapture:
    """Records the screen from the next episode's first snapshot to its last; ``frame`` per draw."""

    def __init__(self, screen: Any) -> None:
        self.app, self.session = screen.app, screen.session
        snap = self.session.snapshot
        # The episode numbered after the one under way, or the one about to start (its first step not taken).
        self.start = snap.episodes + (1 if snap.episode_steps == 0 else 2)
        self.screens: list[Screen] = []
        self.path: Path | None = None
        self.app.notify(f"recording episode {self.start}", timeout=3)

    def frame(self, snap: Any) -> bool:
        """Take this draw if it belongs to the episode; True once the episode has ended (and is saved)."""
        if snap.episodes + 1 < self.start:
            return False  # the episode under way has not ended yet
        if snap.episodes + 1 == self.start and len(self.screens) < MAX_FRAMES:
            self.screens.append(screen_runs(self.app))
            return False
        path = self.save()
        self.app.notify(f"episode recorded: {where(path)}" if path else "nothing to record", timeout=6)
        return True

    def save(self) -> Path | None:
        if not self.screens:
            return None
        width, height = self.app.size
        scene = self.session.scene
        self.path = free_name(folder_for(scene), f"{scene.name}-episode-{self.start}", ".cast")
        write_atomic(self.path, cast_text(self.screens, width, height, 10.0, f"{scene.title} · episode {self.start}"))
        return self.path


def where(path: Path) -> str:
    return os.path.relpath(path)
