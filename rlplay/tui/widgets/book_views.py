"""Views of the book's non-grid worlds: the bandit's arms, and V(s) over a row of states (the
Gambler's capital, the random walk) with the sweeps seen so far and every tied optimal action.

They draw only what a snapshot carries (the env's ``view_extra`` and the agent's view): the
trainer's env is never read from here. Each keeps a short history of its own (sweeps, % optimal)
for its curves (% optimal), bounded, so a frame costs the same however long the run.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np
from rich.text import Text
from textual.widget import Widget

from rlplay.tui.widgets.braille import Braille

SPARK = "▁▂▃▄▅▆▇█"


def book_view(scene: Any) -> Widget | None:
    """The view for a scene's world, if it is one of the book's worlds that has one."""
    env_id = getattr(scene.env, "id", "")
    if env_id.startswith("rlplay/Bandit"):
        return BanditView(id="book")
    if env_id.startswith("rlplay/CarRental"):
        return PolicyMapView(id="book")
    if env_id.startswith(("rlplay/Gambler", "rlplay/RandomWalk")):
        return StateValuesView(ties=env_id.startswith("rlplay/Gambler"), id="book")
    return None


class BanditView(Widget):
    """One row per arm: the agent's estimate as a bar, q*(a) as a tick on it, ★ the best arm, pulls;
    under them the % of optimal pulls in the last 100, and its history as a sparkline."""

    DEFAULT_CSS = """
    BanditView { width: 1fr; height: auto; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._snap: Any = None
        self._optimal: deque[float] = deque(maxlen=200)

    def show(self, snap: Any) -> None:
        if self._snap is not None and snap.version == self._snap.version:
            return
        if snap.world.get("recent_optimal") is not None and (self._snap is None or snap.steps != self._snap.steps):
            self._optimal.append(float(snap.world["recent_optimal"]))
        self._snap = snap
        self.refresh(layout=True)

    def render(self) -> Text:
        snap = self._snap
        if snap is None or "q_star" not in snap.world:
            return Text("no pull yet", style="dim")
        q_star = np.asarray(snap.world["q_star"])
        table = snap.view.q_table
        estimate = np.asarray(table[0]) if table is not None else np.zeros_like(q_star)
        pulls = snap.view.stats.get("pulls", snap.world.get("pulls", ()))
        label = "H" if snap.algo == "gradient-bandit" else "Q"
        width = max(10, self.size.width - 40)
        low, high = min(-3.0, float(q_star.min()), float(estimate.min())), max(3.0, float(q_star.max()), float(estimate.max()))
        place = lambda v: int(round((v - low) / (high - low) * (width - 1)))  # noqa: E731
        zero, best = place(0.0), q_star.max()
        text = Text(no_wrap=True, overflow="crop")
        text.append(f"{'':8}{'q*':>6} {label:>6}  bars: {label}(a), ┃ q*(a), │ zero\n", "dim")
        for a, (q, e) in enumerate(zip(q_star, estimate)):
            star = q >= best
            text.append(f"{'★' if star else ' '}arm {a + 1:2} ", "bold yellow" if star else "")
            text.append(f"{q:+6.2f} {e:+6.2f} ")
            cells = [" "] * width
            end = place(float(e))
            for c in range(min(zero, end), max(zero, end) + 1):
                cells[c] = "█"
            cells[zero] = "│" if cells[zero] == " " else cells[zero]
            tick = place(float(q))
            for c, ch in enumerate(cells):
                style = "bold magenta" if c == tick else "rgb(120,170,255)" if ch == "█" else "dim"
                text.append("┃" if c == tick else ch, style)
            text.append(f" {pulls[a] if a < len(pulls) else 0:>6} pulls\n", "dim")
        recent = snap.world.get("recent_optimal")
        if recent is not None:
            text.append(f"optimal arm pulled: {100 * recent:5.1f}% of the last 100 pulls, "
                        f"{100 * snap.world.get('optimal_share', 0.0):5.1f}% of all\n")
            history = list(self._optimal)[-max(1, self.size.width - 14):]
            text.append("% optimal    ", "dim")
            text.append("".join(SPARK[min(int(v * len(SPARK)), len(SPARK) - 1)] for v in history), "green")
        return text


class StateValuesView(Widget):
    """V(s) over the states in a row as a braille chart (the sweeps seen so far dim, the latest
    bright, the exact values dotted where the agent knows them); with ``ties``, the actions tied
    for best in every state as dots (the Gambler's stakes, all of them)."""

    DEFAULT_CSS = """
    StateValuesView { width: 1fr; height: auto; }
    """

    def __init__(self, ties: bool = False, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.ties = ties
        self._snap: Any = None
        self._sweeps: dict[int, np.ndarray] = {}
        self._rms: deque[float] = deque(maxlen=200)  # the RMS error, one point per frame with new episodes

    def show(self, snap: Any) -> None:
        if self._snap is not None and snap.version == self._snap.version:
            return
        self._sweeps = dict(snap.view.stats.get("kept", {}))  # the DP agents keep V of Figure 4.3's sweeps
        rms = snap.view.stats.get("rms_error")
        if rms is not None and (self._snap is None or snap.episodes != self._snap.episodes):
            self._rms.append(float(rms))
        self._snap = snap
        self.refresh(layout=True)

    def get_content_height(self, container, viewport, width: int) -> int:
        return 14 + (12 if self.ties else 0)

    def _chart(self, rows: int, series: list[tuple[np.ndarray, str, int]], low: float, high: float) -> list[Text]:
        width = max(20, self.size.width - 8)
        canvas = Braille(width, rows)
        for values, style, every in series:
            n = len(values)
            points = [(i * (2 * width - 1) / max(n - 1, 1), (1 - (v - low) / (high - low or 1.0)) * (4 * rows - 1))
                      for i, v in enumerate(values)]
            for (x0, y0), (x1, y1) in zip(points, points[1:]):
                canvas.line(x0, y0, x1, y1, style, every)
        lines = []
        for r in range(rows):
            line = Text(f"{high - (high - low) * r / max(rows - 1, 1):6.2f} " if r in (0, rows - 1) else " " * 7, "dim")
            for c in range(width):
                ch = canvas.cell(r, c)
                line.append(ch or " ", canvas.styles[r][c] if ch else "")
            lines.append(line)
        return lines

    def render(self) -> Text:
        snap = self._snap
        if snap is None or snap.view.values is None:
            return Text("no values yet", style="dim")
        values = np.asarray(snap.view.values)[1:-1]  # the states between the two ends
        stats = snap.view.stats
        series = [(np.asarray(v)[1:-1], "dim", 2) for k, v in sorted(self._sweeps.items())]
        exact = stats.get("exact")
        if exact is not None:
            series.append((np.asarray(exact)[1:-1], "green", 3))
        series.append((values, "bold rgb(255,200,80)", 1))
        everything = np.concatenate([s for s, _, _ in series])
        low, high = min(0.0, float(everything.min())), max(1.0, float(everything.max()))
        text = Text(no_wrap=True, overflow="crop")
        kept = ", ".join(map(str, sorted(self._sweeps)))
        text.append(f"V(s), state 1 … {len(values)}: now bright" + (f"; sweeps {kept} dim" if kept else "")
                    + ("; exact dotted green" if exact is not None else "")
                    + (f"; sweep {stats['sweeps']}" if "sweeps" in stats else "")
                    + (f"; RMS error {stats['rms_error']:.3f}" if stats.get("rms_error") is not None else "") + "\n", "dim")
        for line in self._chart(10, series, low, high):
            text.append_text(line)
            text.append("\n")
        if self.ties and snap.view.policy is not None:
            text.append_text(self._stakes(np.asarray(snap.view.policy)))
        if self._rms:
            history, top = list(self._rms)[-max(1, self.size.width - 22):], max(self._rms)
            text.append(f"RMS error (≤ {top:.2f})   ", "dim")
            text.append("".join(SPARK[min(int(v / (top or 1.0) * len(SPARK)), len(SPARK) - 1)] for v in history), "green")
        return text

    def _stakes(self, policy: np.ndarray) -> Text:
        """Every stake tied for best at each capital (a stake past what the capital allows is the
        largest allowed, so it is drawn there)."""
        width, rows, n = max(20, self.size.width - 8), 10, policy.shape[0] - 2
        canvas = Braille(width, rows)
        top = policy.shape[1]
        for s in range(1, n + 1):
            for a in np.flatnonzero(policy[s] > 0):
                stake = min(a + 1, s, n + 1 - s)
                canvas.dot(round((s - 1) * (2 * width - 1) / max(n - 1, 1)), round((1 - stake / top) * (4 * rows - 1)), "bold cyan")
        text = Text(f"optimal stakes, every tie (within 1e-9 of the best), capital 1 … {n}\n", "dim")
        for r in range(rows):
            text.append(f"{top - (top - 1) * r / (rows - 1):6.0f} " if r in (0, rows - 1) else " " * 7, "dim")
            for c in range(width):
                ch = canvas.cell(r, c)
                text.append(ch or " ", canvas.styles[r][c] if ch else "")
            text.append("\n")
        return text


class PolicyMapView(Widget):
    """Jack's car rental as Figure 4.2 draws a policy: cars at the first place up the side (20 at
    the top), at the second across, in each cell the cars moved (+: first to second); the state
    now is boxed."""

    DEFAULT_CSS = """
    PolicyMapView { width: 1fr; height: auto; }
    """
    SIZE = 21

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._snap: Any = None

    def show(self, snap: Any) -> None:
        if self._snap is None or snap.version != self._snap.version:
            self._snap = snap
            self.refresh(layout=True)

    def render(self) -> Text:
        snap, n = self._snap, self.SIZE
        policy = None if snap is None else (snap.view.policy if snap.view.policy is not None else snap.view.q_table)
        if policy is None:
            return Text("no policy yet", style="dim")
        moves = np.asarray(policy).argmax(axis=1).reshape(n, n) - 5
        first, second = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        moves = np.clip(moves, -second, first)  # a move past the cars there moves them all
        stats = snap.view.stats
        text = Text(no_wrap=True, overflow="crop")
        text.append(f"policy: cars moved first → second (policy updates {stats.get('policy updates', 0)}"
                    + (", stable" if stats.get("stable") else "") + ")\n", "dim")
        here = divmod(int(snap.obs), n) if snap.obs is not None else None
        for i in range(n - 1, -1, -1):
            text.append(f"{i:2} ", "dim")
            for j in range(n):
                m = int(moves[i, j])
                style = "bold reverse" if here == (i, j) else "rgb(255,160,80)" if m > 0 else "rgb(120,170,255)" if m < 0 else "dim"
                text.append(f"{m:+d}" if m else " 0", style)
            text.append("\n")
        text.append("   " + "".join(f"{j:2}" if j % 5 == 0 else "  " for j in range(n)) + "  cars at the second place\n", "dim")
        return text
