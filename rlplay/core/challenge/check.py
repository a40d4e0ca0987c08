"""Checking a challenge's targets for a choice of settings.

Planning targets read π* from the model (:mod:`rlplay.core.optimum`): from the start, follow every
tied optimal action along the move it means (slip aside) and describe each path: the exit it
ends in, whether it passes next to a cliff cell, whether it never ends. A target is met only if
every optimal choice meets it. Learning targets train the scene's agent on seeds 0..N-1 and read
each learned greedy path (:mod:`rlplay.core.run.greedy_path`): met only if every seed meets it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from rlplay.core.errors import RlplayError
from rlplay.core.world.challenge import Challenge, Target
from rlplay.core.world.scenes import Scene

PLAN_HORIZON = 1000


@dataclass(frozen=True)
class TargetResult:
    target: Target
    met: bool
    why: str  # in words: what the optimal (or learned) path does
    paths: tuple[tuple[int, ...], ...] = ()  # the cells of each path checked, for drawing


@dataclass(frozen=True)
class ChallengeResult:
    settings: Mapping[str, float]
    changed: tuple[str, ...]  # settings that differ from the scene's
    rule: str | None  # why the settings break the challenge's rules (None: they keep them)
    targets: tuple[TargetResult, ...]

    def met(self, name: str) -> bool:
        return self.rule is None and next(t.met for t in self.targets if t.target.name == name)


def scene_settings(scene: Scene) -> dict[str, float]:
    """The scene's own values of every setting a challenge may vary."""
    out = {"gamma": float(scene.agent.get("gamma", 1.0)), "slip": scene.env.slip, "step_reward": scene.env.step_reward}
    for name in ("epsilon", "alpha"):
        if name in scene.agent:
            out[name] = float(scene.agent[name])
    return out


def with_settings(scene: Scene, settings: Mapping[str, float]) -> Scene:
    """The scene with these settings (γ, ε, α go to the agent; slip and step reward to the world)."""
    env = dataclasses.replace(scene.env, slip=settings.get("slip", scene.env.slip),
                              step_reward=settings.get("step_reward", scene.env.step_reward))
    agent = dict(scene.agent)
    agent.update({k: settings[k] for k in ("gamma", "epsilon", "alpha") if k in settings})
    return dataclasses.replace(scene, env=env, agent=agent)


def check_settings(settings: Mapping[str, float]) -> None:
    """RlplayError (one line) for a value out of range."""
    gamma, slip = settings.get("gamma"), settings.get("slip")
    if gamma is not None and not 0.0 < gamma <= 1.0:
        raise RlplayError(f"--gamma: expected a number in (0, 1], got {gamma:g}")
    if slip is not None and not 0.0 <= slip <= 1.0:
        raise RlplayError(f"--slip: expected a number in [0, 1], got {slip:g}")
    for name in ("epsilon", "alpha"):
        value = settings.get(name)
        if value is not None and not 0.0 <= value <= 1.0:
            raise RlplayError(f"--{name}: expected a number in [0, 1], got {value:g}")


def check(scene: Scene, asked: Mapping[str, float], stop: Callable[[], bool] | None = None,
          learning: bool = True) -> ChallengeResult:
    """Every target of ``scene``'s challenge for the settings ``asked`` (the rest: the scene's own).
    ``learning`` False skips learning targets (the playground checks those on request)."""
    challenge: Challenge = scene.challenge
    base = scene_settings(scene)
    check_settings(asked)
    settings = {**base, **{k: float(v) for k, v in asked.items() if v is not None}}
    changed = tuple(k for k in settings if k in base and not np.isclose(settings[k], base[k]))
    rule = None
    fixed = [k for k in changed if k not in challenge.vary]
    if fixed:
        rule = f"this challenge keeps {', '.join(fixed)} as the scene has it"
    elif challenge.change_at_most is not None and len(changed) > challenge.change_at_most:
        rule = f"changed {len(changed)} settings ({', '.join(changed)}); this challenge allows {challenge.change_at_most}"
    world = with_settings(scene, settings)
    results = tuple(_learned(world, t, stop) if t.learning else _planned(world, settings, t, stop)
                    for t in challenge.targets if learning or not t.learning)
    return ChallengeResult(settings=settings, changed=changed, rule=rule, targets=results)


def _grid(scene: Scene, slip: float | None = None):
    from rlplay.core.envs.gridworld import GridWorld

    return GridWorld(scene if slip is None else dataclasses.replace(scene, env=dataclasses.replace(scene.env, slip=slip)))


def describe(world, cells: Sequence[int], ends: bool) -> tuple[str, bool | None]:
    """The exit character a path ends in ("none": it never ends), and whether it passes next to a
    cliff (None: the world has none)."""
    flat = "".join(world.spec_grid.rows)
    exit_ = flat[cells[-1]] if ends else "none"
    kinds = world.kinds
    if not (kinds == "cliff").any():
        return exit_, None
    inner = cells[1:-1] if ends else cells[1:]
    near = False
    for s in inner:
        i, j = divmod(int(s), world.ncols)
        near |= any(0 <= i + di < world.nrows and 0 <= j + dj < world.ncols and kinds[i + di][j + dj] == "cliff"
                    for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)))
    return exit_, near


def _holds(t: Target, exit_: str, near: bool | None, steps: int) -> bool:
    cliff_ok = t.cliff is None or (t.cliff == "risk") == bool(near)
    return exit_ == t.exit and cliff_ok and (t.steps_at_most is None or steps <= t.steps_at_most)


def _words(exit_: str, near: bool | None, steps: int) -> str:
    where = "never ends" if exit_ == "none" else f"ends at {exit_} in {steps} step{'' if steps == 1 else 's'}"
    return where if near is None else f"{where}, {'next to' if near else 'away from'} the cliff"


def _planned(scene: Scene, settings: Mapping[str, float], t: Target, stop) -> TargetResult:
    from rlplay.core.optimum import optimal_paths, solve

    if settings["gamma"] >= 1.0 and settings["step_reward"] > 0:
        return TargetResult(t, False, "no optimum: with γ = 1 and a positive step reward the values grow forever")
    world, plain = _grid(scene), _grid(scene, slip=0.0)
    start = np.zeros(world.observation_space.n)
    start[world.start_state] = 1.0
    opt = solve(world.P, start, settings["gamma"], scene.max_steps or PLAN_HORIZON, stop)
    if opt is None:
        return TargetResult(t, False, "stopped")
    intended = lambda s, a: (plain.P[s][a][0][1], plain.P[s][a][0][3])  # noqa: E731 (the move meant, slip aside)
    paths = optimal_paths(opt, intended, world.start_state)
    seen = [(describe(world, cells, ends), len(cells) - 1) for cells, ends in paths]
    met = all(_holds(t, exit_, near, steps) for (exit_, near), steps in seen)
    kinds = sorted({_words(exit_, near, steps) for (exit_, near), steps in seen})
    lead = "the optimal path" if len(paths) == 1 else f"the {len(paths)} optimal paths"
    return TargetResult(t, met, f"{lead}: " + "; ".join(kinds), tuple(cells for cells, _ in paths))


def _learned(scene: Scene, t: Target, stop) -> TargetResult:
    from rlplay.core.envs import step_limit
    from rlplay.core.run.greedy import EVAL_CAP
    from rlplay.core.run.greedy_path import agent_path
    from rlplay.core.run.session import Session

    fails, paths = [], []
    for seed in range(t.seeds):
        session = Session(scene, seed=seed)
        session.run(stop, episodes=t.episodes, publish_hz=0)
        path = agent_path(session.env, session.agent, cap=step_limit(session.env) or EVAL_CAP)
        world = session.env.unwrapped
        exit_, near = describe(world, path.cells, path.end not in ("loop", "cap"))
        paths.append(path.cells)
        if not _holds(t, exit_, near, path.steps):
            fails.append(f"seed {seed} {_words(exit_, near, path.steps)}")
        session.close()
    why = f"{t.seeds - len(fails)} of {t.seeds} seeds" + ("" if not fails else ": " + "; ".join(fails[:3]))
    return TargetResult(t, not fails, why, tuple(paths))
