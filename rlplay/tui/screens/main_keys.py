"""The main screen's keys: each names its footer word, its palette entry and its help line."""

from __future__ import annotations

from rlplay.tui.keys import priority_key
from rlplay.tui.pace import SPEEDS

_key = priority_key  # each of the playground's keys works while a field has focus

MAIN_KEYS = [
    _key("space", "toggle_training", "train/pause", title="Train / pause", help="Start or pause training"),
    _key("n", "hand_step", "step", title="Step", help="One transition by hand"),
    _key("e", "hand_episode", "episode", title="Episode", help="One episode by hand"),
    # Help and quit early: the footer (KeyBar) is cut at the right on narrow terminals.
    _key("question_mark", "help", "help"),
    _key("q", "quit", "quit"),
    _key("u", "policy_update", "policy update",  # policy iteration only (check_action)
         title="Policy update", help="Make the policy greedy for the values so far, now"),
    _key("r", "reset", "reset", title="Reset agent", help="A fresh agent; scene and hyperparameters stay"),
    _key("plus,equals_sign", "speed(1)", "faster"),
    _key("minus", "speed(-1)", "slower"),
    _key("asterisk", f"speed({len(SPEEDS)})", "flat out", show=False, title="Speed max", help="Train as fast as it goes"),
    _key("v", "toggle('show_values')", "values", title="Toggle values", help="Show or hide the values"),
    _key("p", "toggle('show_policy')", "arrows", title="Toggle policy arrows", help="Show or hide the policy arrows"),
    _key("t", "toggle('show_trail')", "trail", show=False, title="Toggle trail", help="Show or hide the trail"),
    _key("o", "optimum", "optimum", title="Optimum overlay",
         help="Mark where the greedy policy is not optimal; tint by V* or V − V*; off"),
    _key("s", "save", "save", title="Save agent", help="Save the agent to a file; the status bar says which"),
    _key("b", "keep_best", "keep best", title="Keep best",
         help="Keep the best evaluation's agent for s to save; again to stop"),
    _key("l", "load", "load", title="Load agent", help="Load a saved agent"),
    _key("c", "change_scene", "scene", title="Change scene", help="Pick a scene or open a scene file"),
    _key("w", "edit_scene", "edit the world", show=False, title="Edit world",
         help="Open this grid world in the scene editor"),
    _key("a", "choose_algorithm", "algorithm", show=False),
    _key("x", "race", "race", title="Race",
         help="Race this agent against another algorithm or settings, on several seeds"),
    _key("i", "internals", "internals (deep agents)", show=False, title="Internals",
         help="A deep agent's training from inside: sparklines of loss, gradient norm, KL, ..."),
    _key("m", "human_mode", "you play", title="You play", help="Take the actions yourself; the agent learns from them"),
    _key("g", "greedy_path", "greedy path", title="Greedy path", help="Draw the greedy policy's path, its loop found"),
        _key("f", "save_screen", "save screen", show=False, title="Save screen",
         help="The screen as SVG and the reward plot's data as CSV, next to the scene"),
    _key("R", "record_episode", "record", show=False, title="Record episode",
         help="Record the next episode as an asciinema cast"),
]
