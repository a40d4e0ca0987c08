"""Running or paused, episode, steps, last return, mean of the last 100, ε, steps/s; and, once
there are greedy evaluations or keep-best is on, a second line: the latest and best evaluation,
when it was solved, and what ``s`` saves."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from rlplay.core.run.keep_best import describe, saved_eval
from rlplay.core.numbers import fmt

BADGE_WIDTH = 11  # " ▶ running ": on a wide bar the second line starts under the first one's fields
WIDE = 100


def speed_label(rate: float | None) -> str:
    return "max" if rate is None else f"{rate:g}/s"


class StatusBar(Widget):
    DEFAULT_CSS = """
    StatusBar { height: 1; background: $panel; color: $text; }
    StatusBar.-evals { height: 2; }
    """

    running: reactive[bool] = reactive(False)
    speed: reactive[float | None] = reactive(None)
    finding_optimum: reactive[bool] = reactive(False)  # the exact optimum is being computed beside training

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._fields: tuple = ()
        self._evals: tuple | None = None

    def show(self, snap: Any) -> None:
        fields = (snap.episodes, snap.steps, snap.last_return, snap.mean_return_100, snap.epsilon,
                  round(snap.steps_per_second) if self.running else None, getattr(snap, "learning", None))
        evals = eval_fields(snap)
        if fields != self._fields or evals != self._evals:
            self._fields, self._evals = fields, evals
            self.set_class(evals is not None, "-evals")
            self.refresh()

    def render(self) -> Text:
        if not self._fields:
            return Text("")
        episodes, steps, last, mean, epsilon, rate, learning = self._fields
        text = Text(no_wrap=True, overflow="ellipsis")
        if self.running:
            text.append(" ▶ running ", "bold black on rgb(90,200,110)")
        else:
            text.append(" ‖ paused  ", "bold black on rgb(240,200,90)")
        if self.speed is not None:  # a pace to watch: first, how to go faster (cut last on a narrow bar)
            text.append(" speed ", "dim")
            text.append(speed_label(self.speed), "bold")
            text.append("  + faster  * max ", "dim")
        parts = [
            ("Episode", f"{episodes:,}"), ("Steps", f"{steps:,}"), ("last", fmt(last)),
            ("mean100", fmt(mean)), ("ε", fmt(epsilon) if epsilon is not None else "–"),
            ("steps/s", f"{rate:,}" if rate is not None else "–"),
        ] + ([("speed", speed_label(self.speed))] if self.speed is None else [])
        if learning is not None:  # a gradient round under way: the world waits for it
            parts.append(("learning", f"{learning[0]}/{learning[1]}"))
        for name, value in parts:
            text.append(f"  {name} " if name != "Episode" else f" {name} ", "dim")
            text.append(value, "bold")
        if self.finding_optimum:
            text.append("  finding the optimum…", "dim italic")
        if self._evals is None:
            return text
        # Two lines, each cut to the width: a long first line must not wrap over the second.
        width = self.size.width
        second = Text(" " * BADGE_WIDTH if width >= WIDE else "")
        second.append_text(eval_line(*self._evals))
        for line in (text, second):
            line.truncate(width, overflow="ellipsis")
        return Text("\n").join((text, second))


def eval_fields(snap: Any) -> tuple | None:
    """What the second line shows, or None for no second line (no evaluation, keep-best off)."""
    means = snap.evaluations[1]
    if not means and not snap.keeps_best:
        return None
    best = snap.best_eval
    saved = saved_eval(snap.keeps_best, snap.kept_eval)
    return (means[-1] if means else None, best.mean if best else None, snap.solved_at_steps,
            describe(saved, best), snap.keeps_best, snap.keeps_best and saved is None)


def eval_line(latest: float | None, best: float | None, solved_at: int | None, saves: str, keeps_best: bool,
              waiting: bool) -> Text:
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append(" eval ", "dim")
    text.append(fmt(latest), "bold")
    text.append(" · best ", "dim")
    text.append(fmt(best), "bold")
    if solved_at is not None:
        text.append(f"  solved at {solved_at:,}", "bold green")
    text.append("  s saves: ", "dim")
    text.append(saves, "bold")
    if waiting:
        text.append(" (keep best: none kept yet)", "dim")
    elif not keeps_best:
        text.append(" (b keeps the best)", "dim")
    return text
