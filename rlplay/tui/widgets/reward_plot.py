"""Episode returns with a moving average, greedy evaluations as dots, the reference lines (the
world's exact optimum where it has a model, and the scene's own ``solved`` level where that
differs), and hyperparameter-change markers.

The session's history is already downsampled (at most ~2000 buckets whatever the run length),
and every series is thinned to what the plot's width can show, so a 100,000-episode run costs
the same to draw as a 100-episode one.
"""

from __future__ import annotations

from typing import Any, Sequence

from textual_plotext import PlotextPlot

from rlplay.tui.widgets.plot_range import episode_ticks, padded_range

MAX_MARKERS = 8  # the latest few; more would hide the curve
TITLE = "Returns"
EVAL_COLOUR = (200, 80, 220)  # magenta: apart from the return (blue), its mean (green) and the markers (orange)
EVAL_MARKER = "●"
OPTIMUM_COLOUR = (90, 200, 110)  # green: the best there is
SOLVED_COLOUR = (80, 200, 220)  # cyan: the scene's own line
HUMAN_COLOUR = (250, 170, 60)  # amber: the episodes you played
HUMAN_MARKER = "◆"


def moving_average(values: Sequence[float], window: int) -> list[float]:
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= window:
            total -= values[i - window]
        out.append(total / min(i + 1, window))
    return out


def thin(episodes: Sequence[int], values: Sequence[float], n: int) -> tuple[list[int], list[float]]:
    """At most ``n`` points: means over equal runs of buckets (the plot cannot show more anyway)."""
    if len(values) <= n:
        return list(episodes), list(values)
    size = -(-len(values) // n)
    xs = [episodes[min(i + size, len(episodes)) - 1] for i in range(0, len(values), size)]
    ys = [sum(values[i:i + size]) / len(values[i:i + size]) for i in range(0, len(values), size)]
    return xs, ys


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#" + "".join(f"{c:02x}" for c in rgb)


class RewardPlot(PlotextPlot):
    DEFAULT_CSS = """
    RewardPlot { height: 1fr; min-height: 6; }
    """

    def __init__(self, solved: float | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.solved = solved
        self.optimum: float | None = None  # the best expected return from the start, where it is known
        self.border_title = TITLE
        self._key: tuple | None = None

    def show(self, history: tuple[tuple[int, ...], tuple[float, ...]], markers: tuple[tuple[int, str], ...],
             evaluations: tuple[tuple[int, ...], tuple[float, ...]] = ((), ()),
             human: tuple[tuple[int, float], ...] = ()) -> bool:
        """Redraw if the data changed; returns whether it did. ``evaluations``: (training episode,
        mean greedy return) of each evaluation, on the same episode axis as ``history``; ``human``:
        (episode, return) of the episodes a person played."""
        key = (history, markers, evaluations, self.optimum, human)
        if key == self._key:
            return False
        self._key = key
        episodes, means = history
        eval_episodes, eval_means = evaluations
        # The border title is the legend of the one series a reader cannot guess.
        self.border_title = TITLE + (f" · [{_hex(EVAL_COLOUR)}]{EVAL_MARKER}[/] greedy eval" if eval_episodes else "") + (
            f" · [{_hex(HUMAN_COLOUR)}]{HUMAN_MARKER}[/] yours" if human else "")
        lines = self.references()
        self.border_subtitle = "  ".join(f"[{_hex(colour)}]━[/] {label}" for label, _, colour in lines)
        plt = self.plt
        plt.clear_data()
        plt.xlabel("episode")
        if not episodes:
            plt.title("returns: no episode finished yet")
        else:
            # The latest changes by name; older ones stay as lines.
            plt.title("  ".join(f"{label} @{episode}" for episode, label in markers[-2:]))
            # Two braille dots per cell across: more points than that only cost drawing time.
            xs, ys = thin(episodes, means, max(2 * self.size.width, 40))
            plt.plot(xs, ys, marker="braille")
            window = max(2, len(ys) // 10)
            if len(ys) >= 3:
                plt.plot(xs, moving_average(ys, window), marker="braille")
        if eval_episodes:
            # One dot per cell across, drawn last so the lines never hide it.
            xs, ys = thin(eval_episodes, eval_means, max(self.size.width, 20))
            plt.scatter(xs, ys, marker=EVAL_MARKER, color=EVAL_COLOUR)
        if human:
            plt.scatter([e for e, _ in human], [r for _, r in human], marker=HUMAN_MARKER, color=HUMAN_COLOUR)
        if episodes:
            shown = [*means, *eval_means, *(r for _, r in human), *(value for _, value, _ in lines)]
            # Title, frame, ticks and label take about 5 of the rows; the canvas has the rest.
            plt.ylim(*padded_range(shown, rows=self.size.height - 5))  # type: ignore[misc]  # there are episodes
            for _, value, colour in lines:
                plt.hline(value, colour)
            for episode, _label in markers[-MAX_MARKERS:]:
                plt.vline(max(episode, episodes[0]), "orange")
            shown_episodes = [episodes[0], episodes[-1], *eval_episodes, *(e for e, _ in human)]
            plt.xticks(*episode_ticks(min(shown_episodes), max(shown_episodes), self.size.width - 8))
        self.refresh()
        return True

    def references(self) -> list[tuple[str, float, tuple[int, int, int]]]:
        """(label, value, colour) of each reference line: the optimum, and ``solved`` where it differs."""
        lines = []
        if self.optimum is not None:
            same = self.solved is not None and abs(self.solved - self.optimum) <= 1e-9 * max(1.0, abs(self.optimum))
            lines.append((f"optimum {self.optimum:.4g}" + (" = solved" if same else ""), self.optimum, OPTIMUM_COLOUR))
            if same:
                return lines
        if self.solved is not None:
            lines.append((f"solved {self.solved:.4g}", self.solved, SOLVED_COLOUR))
        return lines
