"""The playground's captures: `g` saves the screen (SVG) and the plot's data (CSV) next to the
scene; `m` records the next episode as drawn, into an asciinema cast."""

from __future__ import annotations

import csv
import json

from tui_support import GRID, make_app, sync, wait_for

from rlplay.core.world.scenes import load_scene

SIZE = (110, 34)


@sync
async def test_g_saves_the_screen_and_the_plot_data_next_to_the_scene(tmp_path):
    path = tmp_path / "room.toml"
    path.write_text(GRID)
    app = make_app(load_scene(str(path)))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("e", "e", "e")  # three episodes by hand: three points on the plot
        await wait_for(pilot, lambda: app.session.snapshot.episodes == 3)
        await pilot.press("f")
        await wait_for(pilot, lambda: (tmp_path / "room-screen-1.csv").exists())
        notes = [n.message for n in app._notifications]
    svg = (tmp_path / "room-screen-1.svg").read_text()
    assert svg.startswith("<svg") and "Grid&#160;world" in svg  # the SVG writes spaces as &#160;
    rows = list(csv.DictReader((tmp_path / "room-screen-1.csv").open()))
    assert [int(r["episode"]) for r in rows if r["kind"] == "training"] == [1, 2, 3]
    assert any("room-screen-1.svg" in n and "room-screen-1.csv" in n for n in notes)


@sync
async def test_m_records_the_next_episode_as_a_cast(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a bundled scene's captures go to the current folder
    app = make_app("gridworld")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("R")
        for _ in range(40):  # by hand, a draw per step
            await pilot.press("n")
            await pilot.pause()
            if not app.main.capture:
                break
        await wait_for(pilot, lambda: any(tmp_path.glob("*.cast")))
    cast = next(tmp_path.glob("*.cast"))
    assert cast.name == "gridworld-episode-1-1.cast"
    header, *events = [json.loads(line) for line in cast.read_text().splitlines()]
    assert (header["width"], header["height"]) == SIZE
    frames = [e[2] for e in events if e[2].startswith("\x1b[H")]
    assert len(frames) >= 2 and all("Grid world" in f or "Agent" in f for f in frames)
