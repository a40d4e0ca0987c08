"""Recorded episodes: a greedy agent's episodes as snapshots, and screens of them as a cast or a GIF.

:func:`greedy_snapshots` plays the episodes ``rlplay eval`` plays (the same seeds, the final
evaluation's stream, unless a seed is given) and yields one :class:`Snapshot` per step for the
playground's own world views to draw (``rlplay/tui/recorder.py``). A drawn screen is a
:data:`Screen`: its lines as runs of text with a foreground, a background and boldness. Screens
become an asciinema v2 cast (a JSON header, then ``[time, "o", text]`` lines) or, with Pillow
(the ``record`` extra) and a monospace font, an animated GIF.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import unicodedata
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from rlplay.core.envs import make_env, step_limit
from rlplay.core.errors import RlplayError
from rlplay.core.run.evaluation import FINAL, episode_seed
from rlplay.core.run.greedy import EVAL_CAP
from rlplay.core.run.session import Session
from rlplay.core.run.snapshot import Snapshot

RGB = tuple[int, int, int]
Run = tuple[str, RGB | None, RGB | None, bool]  # text, foreground, background (None: the terminal's), bold
Screen = list[list[Run]]
INSTALL_HINT = "pip install 'rlplay[record]'"
FOREGROUND, BACKGROUND = (220, 220, 220), (24, 24, 28)
# Monospace fonts with box drawing and braille, where Debian and matplotlib put them.
FONTS = ("/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf", "/usr/share/fonts/TTF/DejaVuSansMono.ttf",
         "/usr/share/fonts/truetype/liberation/LiberationMono-Regular.ttf")


@dataclasses.dataclass(frozen=True)
class Step:
    """One frame's worth of an episode: which episode, its step and return so far, the snapshot."""

    episode: int  # 1-based
    step: int
    ret: float
    done: bool
    snapshot: Snapshot


def greedy_snapshots(session: Session, episodes: int, seed: int | None = None) -> Iterator[Step]:
    """The greedy policy's episodes, step by step, on an env of their own (training state untouched)."""
    agent = session.agent
    env = make_env(session.scene, discrete_obs=type(agent).tabular)
    cap = step_limit(env) or EVAL_CAP
    base = session.snapshot
    trails = session.world.n_states is not None

    def snap(obs: Any, steps: int, ret: float, trail: list[int]) -> Snapshot:
        raw = getattr(env, "last_raw", None)
        return dataclasses.replace(base, obs=obs, episode_steps=steps, episode_return=ret, view=agent.view(obs),
                                   trail=tuple(trail), last_step=None,
                                   raw_obs=None if raw is None else np.asarray(raw, dtype=np.float64))

    try:
        for i in range(episodes):
            obs, _ = env.reset(seed=episode_seed(session.seed, FINAL, i) if seed is None else seed + i)
            total, trail = 0.0, [int(obs)] if trails else []
            yield Step(i + 1, 0, total, False, snap(obs, 0, total, trail))
            for t in range(1, cap + 1):
                obs, reward, terminated, truncated, _ = env.step(agent.greedy(obs))
                total += float(reward)
                if trails:
                    trail.append(int(obs))
                done = bool(terminated or truncated or t == cap)
                yield Step(i + 1, t, total, done, snap(obs, t, total, trail))
                if done:
                    break
    finally:
        env.close()


def _sgr(fg: RGB | None, bg: RGB | None, bold: bool) -> str:
    codes = ["0"] + (["1"] if bold else []) + ([f"38;2;{fg[0]};{fg[1]};{fg[2]}"] if fg else []) + (
        [f"48;2;{bg[0]};{bg[1]};{bg[2]}"] if bg else [])
    return f"\x1b[{';'.join(codes)}m"


def ansi(screen: Screen) -> str:
    """A screen as terminal output: home, then each line in its colours."""
    lines = ["".join(_sgr(fg, bg, bold) + text for text, fg, bg, bold in line) + "\x1b[0m" for line in screen]
    return "\x1b[H" + "\r\n".join(lines)


def cast_text(screens: list[Screen], width: int, height: int, fps: float, title: str) -> str:
    """An asciinema v2 cast: the header line, then one output event per screen, ``1/fps`` apart."""
    header = {"version": 2, "width": width, "height": height, "title": title,
              "env": {"TERM": "xterm-256color", "SHELL": "/bin/sh"}}
    events = [[0.0, "o", "\x1b[2J"]] + [[round(i / fps, 4), "o", ansi(s)] for i, s in enumerate(screens)]
    events.append([round(len(screens) / fps, 4), "o", "\r\n"])  # the last screen stays up for a frame
    return "\n".join(json.dumps(line, ensure_ascii=False) for line in [header, *events]) + "\n"


def find_font() -> str:
    """A monospace TrueType font: the system's, else the one matplotlib ships."""
    for path in FONTS:
        if os.path.isfile(path):
            return path
    try:
        import matplotlib

        bundled = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSansMono.ttf"
        if bundled.is_file():
            return str(bundled)
    except ImportError:
        pass
    raise RlplayError("--out: no monospace font found (apt-get install fonts-dejavu-core, or pip install matplotlib)")


_BRAILLE_DOTS = ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (0, 3), (1, 3))  # bit i: (column, row)


def _braille(draw: Any, bits: int, x: int, y: int, w: int, h: int, fill: RGB) -> None:
    r = max(1.0, w / 6)
    for i, (dx, dy) in enumerate(_BRAILLE_DOTS):
        if bits >> i & 1:
            cx, cy = x + w * (0.3 + 0.4 * dx), y + h * (0.14 + 0.24 * dy)
            draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=fill)


def gif_bytes(screens: list[Screen], width: int, height: int, fps: float, font_size: int = 14) -> bytes:
    """The screens as an animated GIF, a cell per character in a monospace font (Pillow)."""
    try:
        from PIL import Image, ImageDraw, ImageFont
    except ImportError:
        raise RlplayError(f"--out: Pillow is not installed; {INSTALL_HINT}") from None
    font = ImageFont.truetype(find_font(), font_size)
    bold = ImageFont.truetype(find_font().replace("Mono.ttf", "Mono-Bold.ttf"), font_size) if os.path.isfile(
        find_font().replace("Mono.ttf", "Mono-Bold.ttf")) else font
    left, top, right, bottom = font.getbbox("█")
    cell_w, cell_h = round(font.getlength("M")), bottom - min(top, 0) + 2
    images = []
    for screen in screens:
        image = Image.new("RGB", (cell_w * width, cell_h * height), BACKGROUND)
        draw = ImageDraw.Draw(image)
        for row, line in enumerate(screen[:height]):
            col = 0
            for text, fg, bg, is_bold in line:
                for ch in text:
                    if unicodedata.combining(ch):  # a mark takes no cell (Pillow's plain layout can't place it)
                        continue
                    if col >= width:
                        break
                    x, y = col * cell_w, row * cell_h
                    if bg is not None:
                        draw.rectangle((x, y, x + cell_w - 1, y + cell_h - 1), fill=bg)
                    if 0x2800 < ord(ch) <= 0x28FF:  # braille: its dots drawn, as fonts seldom have them
                        _braille(draw, ord(ch) - 0x2800, x, y, cell_w, cell_h, fg or FOREGROUND)
                    elif ch != " ":
                        draw.text((x, y), ch, font=bold if is_bold else font, fill=fg or FOREGROUND)
                    col += 1
        images.append(image.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE))
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0, optimize=False, disposal=1)
    return buffer.getvalue()
