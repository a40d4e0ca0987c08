"""Where the reward plot goes. Until the first episode ends it shows one line and costs nothing:
plotext (the plot's library, the dearest to import and to draw) comes in with the first data,
after the app's first frame is on screen."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.widget import Widget

EMPTY = "returns: no episode finished yet"


class ReturnsSlot(Widget):
    """Holds the :class:`~rlplay.tui.widgets.reward_plot.RewardPlot`, made with ``plot_kwargs``
    once :meth:`show` (the plot's own, same arguments) first gets an episode or an evaluation."""

    DEFAULT_CSS = """
    ReturnsSlot { height: 1fr; min-height: 6; text-align: center; color: $text-muted; }
    ReturnsSlot > RewardPlot { border: none; height: 1fr; min-height: 0; }
    """

    def __init__(self, plot_kwargs: dict[str, Any] | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.plot_kwargs = dict(plot_kwargs or {})
        self.plot: Any = None  # the RewardPlot, once there is something to plot
        self.border_title = "Returns"
        self._last: tuple[tuple, dict] | None = None
        self.optimum: float | None = None  # the world's best expected return, drawn as a reference line
        self.title: str | None = None  # what the line is, where it is not the returns (a prediction's error)

    def render(self) -> Text:
        return Text(EMPTY if self.plot is None else "")

    def show(self, history: tuple, *args: Any, **kwargs: Any) -> bool:
        """Redraw if the data changed; returns whether it did (as ``RewardPlot.show``)."""
        evaluations = args[1] if len(args) > 1 else kwargs.get("evaluations", ((), ()))
        if self.plot is None:
            if not history[0] and not evaluations[0]:
                return False
            from rlplay.tui.widgets.reward_plot import RewardPlot

            self.plot = RewardPlot(**self.plot_kwargs)
            self.mount(self.plot)
            self.call_after_refresh(self._redraw)  # once it has its size, for its thinning and range
        self._last = ((history, *args), kwargs)
        self.plot.optimum = self.optimum
        drawn = self.plot.show(history, *args, **kwargs)
        self.border_title, self.border_subtitle = self.title or self.plot.border_title, self.plot.border_subtitle
        return drawn

    def _redraw(self) -> None:
        if self._last is not None:
            self.plot._key = None  # the same data, drawn again at the plot's real size
            self.show(*self._last[0], **self._last[1])
