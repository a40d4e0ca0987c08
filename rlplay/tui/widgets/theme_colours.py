"""The grid's colours from the app's theme: values from the theme's error (low) through its panel
to its success (high) colour, goal/hole/cliff/wall/agent/trail/arrows from the matching theme
colours, so a light theme gives a light grid. Recomputed when the theme changes (ctrl+p)."""

from __future__ import annotations

from typing import Mapping, NamedTuple

from rich.style import Style
from textual.color import Color

RGB = tuple[int, int, int]


class GridColours(NamedTuple):
    fixed: dict[str, Style]  # cells whose colour says what they are, not their value
    wall: Style
    plain: Style  # a cell with no value to show
    agent: Style
    trail: Style
    arrow: Style
    scale: tuple[RGB, RGB, RGB]  # low, middle, high values


def _colour(variables: Mapping[str, str], name: str, default: str) -> Color:
    try:
        return Color.parse(variables.get(name, default))
    except Exception:  # a variable that is not a plain colour ("auto 60%"): the fallback
        return Color.parse(default)


def _rgb(colour: Color) -> RGB:
    return colour.r, colour.g, colour.b


def grid_colours(variables: Mapping[str, str]) -> GridColours:
    """The grid's colours for a theme, given as the app's CSS variables (``app.get_css_variables()``)."""
    get = lambda name, default: _colour(variables, name, default)  # noqa: E731
    background, foreground = get("background", "#121212"), get("foreground", "#E0E0E0")
    panel = get("panel", "#242F38")
    success, error, warning = get("success", "#4EBF71"), get("error", "#B93C5B"), get("warning", "#FEA62B")
    primary = get("primary", "#0178D4")

    def cell(bg: Color) -> Style:
        return Style(color=bg.get_contrast_text(1.0).rich_color, bgcolor=bg.rich_color, bold=True)

    return GridColours(
        fixed={"goal": cell(success), "hole": cell(primary.blend(background, 0.6)), "cliff": cell(error.blend(background, 0.3))},
        wall=Style(color=foreground.blend(background, 0.5).rich_color),
        plain=Style(bgcolor=panel.rich_color),
        agent=Style(color=warning.rich_color, bold=True),
        trail=Style(color=warning.blend(foreground, 0.35).rich_color),
        arrow=Style(color=foreground.rich_color),
        scale=(_rgb(error.blend(panel, 0.25)), _rgb(panel), _rgb(success.blend(panel, 0.25))),
    )
