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


def bars(hist: Histogram, room: int | None = None) -> str:
    """The counts as bars; where fewer than their number fit in ``room`` cells, neighbouring bins are
    added up in pairs (16 bins, 8, 4…) so the shape stays whole."""
    counts = list(hist.counts)
    while room is not None and len(counts) > max(room, 1) and len(counts) % 2 == 0:
        counts = [a + b for a, b in zip(counts[::2], counts[1::2])]
    top = max(counts, default=0)
    return "".join(BARS[0 if c == 0 else max(1, min(len(BARS) - 1, round(c / top * (len(BARS) - 1))))] if top else " "
                   for c in counts)


def bug_label(name: str) -> str:
    return name.removeprefix("bug_").replace("_", " ")


def internals_text(inside: Internals | None, width: int, warning: str = "yellow",
                   action_names: Sequence[str] = ()) -> Text:
    """The panel's text for ``inside`` at ``width`` cells: one line per item, none wider than ``width``
    (a line Textual wrapped would push the last ones out of the panel). ``action_names``: the env's
    names for the actions (CartPole's left and right), used where there is one per action."""
    if inside is None:
        return Text("the internals panel is for deep agents (dqn, ppo, actor-critic, reinforce)", style="dim")
    lines: list[Text] = []
    for name in inside.bugs:
        lines.append(Text(f"⚠ bug on: {bug_label(name)}", style=f"bold {warning}"))
    if not inside.updates:
        lines.append(Text("no update yet: they start once learning does", style="dim"))
    for name, value in inside.facts:
        lines.append(Text.assemble((f"{name:<{LABEL_WIDTH + 1}}", "dim"), value))
    spark_width = max(width - LABEL_WIDTH - VALUE_WIDTH - 2, 4)
    for series in inside.series:
        if series.values:
            lines.append(Text.assemble((f"{LABELS.get(series.name, series.name):<{LABEL_WIDTH}}", "dim"),
                                       (f"{sparkline(series.values, spark_width):<{spark_width}}", "bold"),
                                       f" {sci(series.last):>{VALUE_WIDTH}}"))
    for hist in inside.histograms:
        if hist.n:
            low, high = sci(hist.low), sci(hist.high)
            room = width - LABEL_WIDTH - len(low) - len(high) - 2
            lines.append(Text.assemble((f"{hist.name:<{LABEL_WIDTH}}", "dim"), low + " ",
                                       (bars(hist, room), "bold"), f" {high}"))
    q = inside.q_values
    if q is not None:
        # One line per action, "Q(s,left)  17.9 ± 3.39", over a sample of the replay memory.
        names = action_names if len(action_names) == len(q.actions) else q.actions
        for i, (name, mean, std) in enumerate(zip(names, q.mean, q.std)):
            line = Text.assemble((f"{'Q(s,' + name + ')':<{LABEL_WIDTH}}", "dim"), f"{mean:.3g} ± {std:.2g}")
            note = f"  over {q.states} stored"
            if i == 0 and line.cell_len + len(note) <= width:
                line.append(note, "dim")
            lines.append(line)
    for line in lines:
        line.truncate(width, overflow="ellipsis")
    return Text("\n").join(lines)


class InternalsPanel(Widget):
    DEFAULT_CSS = """
    InternalsPanel { height: 1fr; display: none; }
    """

    def __init__(self, action_names: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._inside: Internals | None = None
        self.action_names = tuple(action_names)
        self.border_title = "Internals"

    def show(self, inside: Internals | None) -> None:
        if inside is not self._inside:
            self._inside = inside
            if self.display:
                self.refresh()

    def render(self) -> Text:
        warning = self.app.get_css_variables().get("warning", "yellow")
        return internals_text(self._inside, max(self.size.width, 20), warning, self.action_names)


def place_internals(screen: Any, shown: bool, short: bool) -> None:
    """Show the internals panel, or the values panel, in its place; on a short terminal give it
    the inspector's rows and most of the agent's. Set on those panels alone: a class on the screen
    restyled every widget on it (80 ms on CartPole here, most of the i key's time to the screen)."""
    from rlplay.tui.widgets.agent_panel import AgentPanel
    from rlplay.tui.widgets.inspector import StepInspector

    for widget in screen.query("#values"):
        widget.display = not shown
    for panel in screen.query(InternalsPanel):
        panel.display = shown
        panel.refresh()
    for inspector in screen.query(StepInspector):
        inspector.display = not (shown and short)
    for agent in screen.query(AgentPanel):
        agent.styles.max_height = 5 if shown and short else None
