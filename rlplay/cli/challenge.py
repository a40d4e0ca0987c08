"""``rlplay challenge SCENE --gamma G --slip N --step-reward R`` (which targets the optimal policy
meets for those settings) and ``rlplay challenges`` (the bundled challenges, and which this user has met)."""

from __future__ import annotations

import argparse
import json
import sys

from rlplay.core.world.challenge import SETTINGS


def _number(flag: str, text: str | None) -> float | None:
    from rlplay.core.errors import RlplayError

    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise RlplayError(f"{flag}: expected a number, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    from rlplay.core.challenge.check import check
    from rlplay.core.challenge.progress import record_met
    from rlplay.core.errors import RlplayError
    from rlplay.core.world.scenes import is_bundled, load_scene, resolve

    scene = load_scene(args.scene)
    if scene.challenge is None:
        raise RlplayError(f"{scene.source}: challenge: this scene has no [challenge] table; see `rlplay challenges`")
    asked = {name: _number("--" + name.replace("_", "-"), getattr(args, name)) for name in SETTINGS}
    result = check(scene, {k: v for k, v in asked.items() if v is not None})
    met = {t.target.name: result.met(t.target.name) for t in result.targets}
    if is_bundled(resolve(args.scene)):
        record_met(scene.name, [name for name, ok in met.items() if ok])
    if args.json:
        print(json.dumps({"targets": met}))
        return 0
    shown = ", ".join(f"{k.replace('_', ' ')} {v:g}" for k, v in result.settings.items())
    print(f"{scene.title}: {shown}")
    if result.rule:
        print(f"  not allowed: {result.rule}")
    for t in result.targets:
        mark = "met" if result.met(t.target.name) else "not met"
        print(f"  {t.target.name}  {mark:7}  {t.target.text} — {t.why}")
    return 0


def listing(args: argparse.Namespace) -> int:
    from rlplay.core.challenge.progress import met_targets, progress_file
    from rlplay.core.world.scenes import bundled_names, load_scene

    met = met_targets()
    for name in bundled_names():
        scene = load_scene(name)
        if scene.challenge is None:
            continue
        done = set(met.get(name, ()))
        targets = scene.challenge.targets
        print(f"{name}: {scene.title} ({sum(t.name in done for t in targets)} of {len(targets)} met)")
        for t in targets:
            print(f"  [{'x' if t.name in done else ' '}] {t.name}  {t.text}")
    print(f"(kept in {progress_file()})", file=sys.stderr)
    return 0
