"""Keys that name their own command-palette entry, and the screens whose palette is made of them.

A screen writes each key once, in its ``BINDINGS``: the footer (KeyBar), the ``?`` help and the
command palette (ctrl+p) all read it from there, so a key and its command cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Iterable

from textual.actions import parse as parse_action
from textual.app import SystemCommand
from textual.binding import Binding
from textual.dom import DOMNode
from textual.keys import key_to_character
from textual.screen import Screen

# Keys Textual names no character for, as a person types them.
TYPED = {"plus": "+", "minus": "-"}


@dataclass(frozen=True)
class Key(Binding):
    """A binding and its palette entry: ``title`` (empty: not in the palette) and ``help``."""

    title: str = ""
    help: str = ""


def priority_key(key: str, action: str, description: str, *, show: bool = True,
                 title: str = "", help: str = "") -> Key:
    # priority: the key works even when a hyperparameter field has focus.
    return Key(key, action, description, show=show, priority=True, title=title, help=help)


def key_name(binding: Binding) -> str:
    """The first of a binding's keys as a person reads it: "?" for question_mark, "space", "ctrl+s"."""
    first = binding.key.split(",")[0]
    character = TYPED.get(first) or key_to_character(first)
    return character if character is not None and character.isprintable() and not character.isspace() else first


def key_commands(node: DOMNode) -> Iterable[SystemCommand]:
    """The palette entries of ``node``'s keys, those its check_action allows now; each runs the key's action."""
    for binding in node.BINDINGS:
        if not isinstance(binding, Key) or not binding.title:
            continue
        _namespace, name, parameters = parse_action(binding.action)
        if node.check_action(name, parameters):
            yield SystemCommand(binding.title, f"{binding.help} ({key_name(binding)})",
                                partial(getattr(node, f"action_{name}"), *parameters))


class CommandScreen(Screen):
    """A screen that gives the command palette its own commands: its keys', then any others."""

    def command_nodes(self) -> Iterable[DOMNode]:
        """Whose keys make the palette's entries (a screen may add a widget's)."""
        return (self,)

    def more_commands(self) -> Iterable[SystemCommand]:
        """Commands without a key of their own."""
        return ()

    def commands(self) -> Iterable[SystemCommand]:
        for node in self.command_nodes():
            yield from key_commands(node)
        yield from self.more_commands()

    def help_keys(self) -> list[tuple[str, str]]:
        """The ``?`` screen's lines: every key in BINDINGS, in order, and what it does."""
        return [self.help_line(binding) for binding in self.BINDINGS if isinstance(binding, Binding)]

    def help_line(self, binding: Binding) -> tuple[str, str]:
        return key_name(binding), binding.description
