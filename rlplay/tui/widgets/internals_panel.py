"""The internals panel (``i``): a deep agent's training from inside, as sparklines and a histogram.

It draws the :class:`rlplay.core.agents.internals.Internals` a snapshot carries and computes
nothing from the agent, so it works the same whichever thread or process trains.
"""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.widget import Widget

from rlplay.core.agents.internals import Histogram, Internals
from rlplay.core.numbers import sci

BARS = "▁▂▃▄▅▆▇█"
LABELS = {"loss": "loss", "grad_norm": "grad norm", "td_abs": "|TD error|", "q_mean": "Q on batch",
          "age": "sample age", "epsilon": "ε", "entropy": "entropy", "approx_kl": "approx KL",
          "clip_fraction": "clip frac", "explained_variance": "expl. var", "adv_mean": "adv mean",
          "adv_std": "adv spread", "lr": "lr"}
LABEL_WIDTH, VALUE_WIDTH = 11, 8


def sparkline(values: Sequence[float], width: int) -> str:
    """The last ``width`` values as bars scaled from their own min to max."""
    shown = list(values)[-width:] if width > 0 else []
    if not shown:
        return ""
    low, high = min(shown), max(shown)
    span = high - low
    return "".join(BARS[0 if span <= 0 else min(int((v - low) / span * len(BARS)), len(BARS) - 1)] for v in shown)


def bars(hist: Histogram) -> str:
    top = max(hist.counts, default=0)
    return "".join(BARS[0 if c == 0 else max(1, min(len(BARS) - 1, round(c / top * (len(BARS) - 1))))] if top else " "
                   for c in hist.counts)


def bug_label(name: str) -> str:
    return name.removeprefix("bug_").replace("_", " ")


def internals_text(inside: Internals | None, width: int, warning: str = "yellow") -> Text:
    """The panel's text for ``inside`` at ``width`` cells."""
    if inside is None:
        return Text("the internals panel is for deep agents (dqn, ppo, actor-critic, reinforce)", style="dim")
    text = Text(no_wrap=True, overflow="ellipsis")
    for name in inside.bugs:
        text.append(f"⚠ bug on: {bug_label(name)}\n", style=f"bold {warning}")
    if not inside.updates:
        text.append("no update yet: they start once learning does\n", style="dim")
    for name, value in inside.facts:
        text.append(f"{name:<{LABEL_WIDTH + 3}}", "dim").append(value + "\n")
    spark_width = max(width - LABEL_WIDTH - VALUE_WIDTH - 2, 4)
    for series in inside.series:
        if not series.values:
            continue
        text.append(f"{LABELS.get(series.name, series.name):<{LABEL_WIDTH}}", "dim")
        text.append(f"{sparkline(series.values, spark_width):<{spark_width}}", "bold")
        text.append(f" {sci(series.last):>{VALUE_WIDTH}}\n")
    for hist in inside.histograms:
        if hist.n:
            text.append(f"{hist.name:<{LABEL_WIDTH}}", "dim").append(sci(hist.low) + " ")
            text.append(bars(hist), "bold").append(f" {sci(hist.high)}\n")
    q = inside.q_values
    if q is not None:
        # One line: "Q(s,·) 0 17.9±3.39  1 18±3.31", over a sample of the replay memory.
        text.append(f"{'Q(s,·)':<{LABEL_WIDTH}}", "dim")
        for name, mean, std in zip(q.actions, q.mean, q.std):
            text.append(f"{name} ", "dim").append(f"{mean:.3g}±{std:.2g}  ")
        text.append(f"({q.states} stored)\n", "dim")
    return text


class InternalsPanel(Widget):
    DEFAULT_CSS = """
    InternalsPanel { height: 1fr; display: none; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._inside: Internals | None = None
        self.border_title = "Internals"

    def show(self, inside: Internals | None) -> None:
        if inside is not self._inside:
            self._inside = inside
            if self.display:
                self.refresh()

    def render(self) -> Text:
        warning = self.app.get_css_variables().get("warning", "yellow")
        return internals_text(self._inside, max(self.size.width, 20), warning)
