"""Scenes: a world plus a preset, read from a TOML file and validated up front.

Every problem is reported as one :class:`SceneError` line naming the file, the field (and the
map row/column where it applies) and what was expected. ``rlplay check``, ``rlplay train`` and
the TUI all load scenes through :func:`load_scene`, so they agree on what is valid.
"""

from __future__ import annotations

import tomllib
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from rlplay.core.errors import SceneError
from rlplay.core.paths import refuse_module_id
from rlplay.core.world.reader import FieldReader
from rlplay.core.world.teleport import TELEPORT, check_targets, read_target

CELL_TYPES = ("floor", "wall", "start", "goal", "hole", "cliff")
ON_ENTER = ("end", "restart", "none")  # what the editor's `o` cycles through
DIRECTIONS = {"up": (-1, 0), "right": (0, 1), "down": (1, 0), "left": (0, -1)}
# King's moves (Exercise 6.9): the four directions and the four diagonals, clockwise from up,
# and optionally a ninth action that stays put (only the wind moves the agent then).
STEPS = {**DIRECTIONS, "up-right": (-1, 1), "down-right": (1, 1), "down-left": (1, -1), "up-left": (-1, -1), "stay": (0, 0)}
KING = ("up", "up-right", "right", "down-right", "down", "down-left", "left", "up-left")
MOVES = ("four", "king", "king+stay")
EVALUATIONS = ("greedy", "sampled")  # sampled: where the best policy is stochastic (the aliased corridor)


@dataclass(frozen=True)
class CellType:
    """What a map character is: its kind, the reward for entering it, and what entering does."""

    kind: str
    reward: float | None = None  # None: the scene's step_reward
    on_enter: str = "none"
    target: tuple[int, int] | None = None  # teleport cells: where every action from them lands (0-based)


DEFAULT_LEGEND: dict[str, CellType] = {
    ".": CellType("floor"),
    "F": CellType("floor"),
    "#": CellType("wall"),
    "S": CellType("start"),
    "G": CellType("goal", on_enter="end"),
    "H": CellType("hole", on_enter="end"),
    "C": CellType("cliff", reward=-100.0, on_enter="restart"),
}


@dataclass(frozen=True)
class GridSpec:
    """A grid world: an ASCII map with a legend, a per-step reward, an optional slip and wind."""

    rows: tuple[str, ...]
    legend: Mapping[str, CellType]
    step_reward: float = 0.0
    slip: float = 0.0
    actions: tuple[str, ...] = ("up", "right", "down", "left")  # the action names, in action order
    wind: tuple[int, ...] | None = None  # upward push per column (Example 6.5); None: no wind
    stochastic_wind: bool = False  # where there is wind, it is one less or one more a third of the time each
    moves: str = "four"  # "four", "king" (8 actions, Exercise 6.9) or "king+stay" (a 9th that stays put)
    bump_reward: float | None = None  # a move into the edge or a wall (the agent stays): None: the cell's own reward
    continuing: bool = False  # no goal: episodes end only at max_steps (Example 3.5)

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.rows), len(self.rows[0])


@dataclass(frozen=True)
class GymSpec:
    """A gymnasium environment by id, with keyword arguments and an optional discretiser."""

    id: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    bins: tuple[int, ...] | None = None
    low: tuple[float, ...] | None = None
    high: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Scene:
    name: str
    title: str
    description: str
    source: str  # the file it came from, for messages
    text: str  # the TOML text itself, stored in saved agents so they load anywhere
    env: GridSpec | GymSpec
    algo: str
    agent: Mapping[str, Any]
    seed: int = 0
    max_steps: int | None = None
    episodes: int = 500
    steps: int | None = None
    eval_episodes: int = 10
    solved: float | None = None  # reference line for plots, and the level a greedy evaluation must reach
    eval_every: int | None = None  # env steps between greedy evaluations while training
    checkpoint_episodes: int | None = None  # episodes per such evaluation (default: eval_episodes)
    stop_on_solved: bool = False  # stop training at the first evaluation that reaches `solved`
    stop_at: float | None = None  # ... or this level instead, a margin above `solved` (None: `solved`)
    keep_best: bool = False  # keep the best evaluation's learned state and end with it
    keep_from: float | None = None  # ... only an evaluation at or above this level (None: any)
    max_return: float | None = None  # the most one episode can return: lets an evaluation stop once decided
    evaluation: str = "greedy"  # how evaluation acts: "greedy", or "sampled" from the policy (a stochastic optimum)
    challenge: Any = None  # a world.challenge.Challenge: targets to meet (None: no challenge)

    @property
    def is_grid(self) -> bool:
        return isinstance(self.env, GridSpec)

    @property
    def box(self) -> tuple[tuple[float, ...], tuple[float, ...]] | None:  # [env.discretise] low, high, if given
        env = self.env
        return (env.low, env.high) if isinstance(env, GymSpec) and env.low and env.high else None


@dataclass(frozen=True)
class SceneText:
    """A scene as it travels (to a worker process, a Ray task): its TOML text, not its path."""

    text: str
    name: str
    source: str  # the file it came from, for messages

    @classmethod
    def of(cls, ref: str | Scene) -> "SceneText":
        """A bundled scene's name or a scene file (loaded, so checked), or a scene already loaded."""
        scene = load_scene(ref) if isinstance(ref, str) else ref
        return cls(text=scene.text, name=scene.name, source=scene.source)

    def parse(self) -> Scene:
        return parse_scene(self.text, source=self.source, name=self.name)


def scenes_dir() -> Path:
    """Where the bundled scenes are: the package data of ``rlplay.scenes``, a folder (as
    ``importlib.resources`` finds it, without its imports: ~5 ms of the first frame)."""
    from rlplay import scenes as bundled

    return Path(bundled.__file__).parent


def bundled_names() -> list[str]:
    names = sorted(p.stem for p in scenes_dir().glob("*.toml"))
    first = [n for n in ("gridworld", "cliff", "frozenlake", "frozenlake8x8", "maze", "cartpole") if n in names]
    return first + [n for n in names if n not in first]


def is_bundled(path: Path) -> bool:
    """Whether ``path`` is one of the bundled scene files, which nothing ever overwrites."""
    return path.resolve().parent == scenes_dir().resolve()


def resolve(ref: str) -> Path:
    """A bundled scene name or a path to a ``.toml`` file."""
    path = Path(ref)
    if path.suffix == ".toml" or path.is_file() or "/" in ref:
        if not path.is_file():
            raise SceneError(ref, None, "no such file")
        return path
    bundled = scenes_dir() / f"{ref}.toml"
    if not bundled.is_file():
        raise SceneError(ref, None, "unknown scene; expected a .toml file or one of " + ", ".join(bundled_names()))
    return bundled


def read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(str(path), None, f"cannot read the file ({exc.__class__.__name__})") from None


def load_scene(ref: str, *, light: bool = False) -> Scene:
    """``light``: its algorithm checked without numpy (see :func:`~rlplay.core.world.fit.check_algo`)."""
    path = resolve(ref)
    text = read_text(path)
    source = ref if path.parent == scenes_dir() else str(path)
    return parse_scene(text, source=source, name=path.stem, light=light)


def parse_scene(text: str, source: str, name: str, *, light: bool = False) -> Scene:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(source, None, f"invalid TOML: {exc}") from None
    r = FieldReader(source, data)
    r.keys("", data, ("title", "description", "seed", "max_steps", "env", "agent", "train", "challenge"))
    title = r.get(data, "title", str)
    description = " ".join(r.get(data, "description", str).split())
    seed = r.get(data, "seed", int, default=0, low=0)
    max_steps = r.get(data, "max_steps", int, default=None, low=1)
    env_table = r.get(data, "env", dict)
    kind = r.get(env_table, "kind", str, prefix="env.", choices=("grid", "gym"))
    env: GridSpec | GymSpec = _grid(r, env_table) if kind == "grid" else _gym(r, env_table, light)
    agent_table = dict(r.get(data, "agent", dict))
    algo = r.get(agent_table, "algo", str, prefix="agent.")
    agent_table.pop("algo")
    train = r.get(data, "train", dict, default={})
    r.keys("train.", train, ("episodes", "steps", "eval_episodes", "solved", "eval_every", "checkpoint_episodes",
                             "stop_on_solved", "stop_at", "keep_best", "keep_from", "evaluation",
                             "max_return"))
    scene = Scene(
        name=name, title=title, description=description, source=source, text=text, env=env,
        algo=algo, agent=agent_table, seed=seed, max_steps=max_steps,
        episodes=r.get(train, "episodes", int, prefix="train.", default=500, low=1),
        steps=r.get(train, "steps", int, prefix="train.", default=None, low=1),
        eval_episodes=r.get(train, "eval_episodes", int, prefix="train.", default=10, low=0),
        solved=r.get(train, "solved", float, prefix="train.", default=None),
        eval_every=r.get(train, "eval_every", int, prefix="train.", default=None, low=1),
        checkpoint_episodes=r.get(train, "checkpoint_episodes", int, prefix="train.", default=None, low=1),
        stop_on_solved=r.get(train, "stop_on_solved", bool, prefix="train.", default=False),
        stop_at=r.get(train, "stop_at", float, prefix="train.", default=None),
        keep_best=r.get(train, "keep_best", bool, prefix="train.", default=False),
        keep_from=r.get(train, "keep_from", float, prefix="train.", default=None),
        max_return=r.get(train, "max_return", float, prefix="train.", default=None),
        evaluation=r.get(train, "evaluation", str, prefix="train.", default="greedy", choices=EVALUATIONS),
    )
    if isinstance(env, GridSpec) and env.continuing and max_steps is None:
        r.fail("max_steps", "missing; a continuing world (env.continuing) ends its episodes only there")
    if scene.stop_on_solved and scene.solved is None:
        r.fail("train.stop_on_solved", "needs train.solved, the level an evaluation must reach")
    if scene.stop_at is not None and not scene.stop_on_solved:
        r.fail("train.stop_at", "needs train.stop_on_solved = true (it is the level that stops training)")
    if scene.keep_from is not None and not scene.keep_best:
        r.fail("train.keep_from", "needs train.keep_best = true (it is the level an evaluation must reach to be kept)")
    if (scene.stop_on_solved or scene.keep_best) and scene.eval_every is None:
        r.fail("train.stop_on_solved" if scene.stop_on_solved else "train.keep_best",
               "needs train.eval_every, the env steps between evaluations")
    # Here, not at the top: importing this module must not import the agents (and numpy with them).
    from rlplay.core.world.fit import check_algo

    check_algo(scene, algo, agent_table, light=light)
    if data.get("challenge") is None:  # most scenes: the challenges' module not even imported
        return scene
    from rlplay.core.world.challenge import parse_challenge

    challenge = parse_challenge(r, data.get("challenge"), env.legend if isinstance(env, GridSpec) else None)
    return scene if challenge is None else replace(scene, challenge=challenge)


def _grid(r: FieldReader, t: dict) -> GridSpec:
    r.keys("env.", t, ("kind", "map", "legend", "step_reward", "slip", "actions", "moves", "wind", "stochastic_wind", "bump_reward", "continuing"))
    raw = r.get(t, "map", str, prefix="env.")
    rows = tuple(line.strip() for line in raw.strip("\n").splitlines() if line.strip())
    if not rows:
        r.fail("env.map", "expected at least one row")
    legend = dict(DEFAULT_LEGEND)
    for char, entry in r.get(t, "legend", dict, prefix="env.", default={}).items():
        where = f"env.legend.{char}"
        if len(char) != 1 or char.isspace():
            r.fail(where, "expected a single non-space character as the key")
        if not isinstance(entry, dict):
            r.fail(where, f"expected a table like {{ type = \"goal\", reward = 1 }}, got {entry!r}")
        r.keys(where + ".", entry, ("type", "reward", "on_enter", "target"))
        kind = r.get(entry, "type", str, prefix=where + ".", choices=CELL_TYPES)
        base = next((c for c in DEFAULT_LEGEND.values() if c.kind == kind), CellType(kind))
        legend[char] = CellType(
            kind=kind,
            reward=r.get(entry, "reward", float, prefix=where + ".", default=base.reward),
            on_enter=r.get(entry, "on_enter", str, prefix=where + ".", default=base.on_enter, choices=ON_ENTER + (TELEPORT,)),
            target=read_target(r, entry, where),
        )
    width = len(rows[0])
    for i, row in enumerate(rows, 1):
        if len(row) != width:
            r.fail("env.map", f"row {i} has {len(row)} cells; expected {width} like row 1 (the map must be rectangular)",
                   tuple((i - 1, j) for j in range(len(row))))
        for j, ch in enumerate(row, 1):
            if ch not in legend:
                r.fail("env.map", f"row {i}, column {j}: unknown cell {ch!r}; expected one of {' '.join(legend)} (or add it to env.legend)",
                       ((i - 1, j - 1),))
    check_targets(r, rows, legend)
    starts = [(i, j) for i, row in enumerate(rows) for j, ch in enumerate(row) if legend[ch].kind == "start"]
    if not starts:
        r.fail("env.map", "no start cell; expected exactly one (S)")
    if len(starts) > 1:
        where = ", ".join(f"row {i + 1} column {j + 1}" for i, j in starts[:3])
        r.fail("env.map", f"{len(starts)} start cells ({where}); expected exactly one", tuple(starts))
    moves = r.get(t, "moves", str, prefix="env.", default="four", choices=MOVES)
    slip = r.get(t, "slip", float, prefix="env.", default=0.0, low=0.0, high=1.0)
    if moves == "four":
        actions = tuple(r.get(t, "actions", list, prefix="env.", default=["up", "right", "down", "left"]))
        if sorted(map(str, actions)) != sorted(DIRECTIONS) or not _cyclic(actions):
            r.fail("env.actions", "expected the four directions up, right, down, left in clockwise or anticlockwise order")
    else:
        if "actions" in t:
            r.fail("env.actions", f'only for moves = "four"; with moves = "{moves}" the actions are ' + ", ".join(KING))
        if slip > 0:
            r.fail("env.slip", f'only for moves = "four" (slipping is sideways to the intended move); got moves = "{moves}"')
        actions = KING + (("stay",) if moves == "king+stay" else ())
    spec = GridSpec(
        rows=rows, legend=legend,
        step_reward=r.get(t, "step_reward", float, prefix="env.", default=0.0),
        slip=slip, actions=actions, wind=_wind(r, t, width, len(rows)),
        stochastic_wind=r.get(t, "stochastic_wind", bool, prefix="env.", default=False), moves=moves,
        bump_reward=r.get(t, "bump_reward", float, prefix="env.", default=None), continuing=r.get(t, "continuing", bool, prefix="env.", default=False))
    if spec.stochastic_wind and spec.wind is None:
        r.fail("env.stochastic_wind", "needs env.wind, the strength of the wind in each column")
    if not spec.continuing and not _goal_reachable(spec, starts[0]):
        i, j = starts[0]
        r.fail("env.map", f"no goal is reachable from the start (row {i + 1}, column {j + 1}); expected a path to a G cell",
               ((i, j),))
    return spec


def _wind(r: FieldReader, t: dict, ncols: int, nrows: int) -> tuple[int, ...] | None:
    """One upward push per column, 0 to the map's height (Example 6.5: 0 0 0 1 1 1 2 2 1 0)."""
    wind = r.get(t, "wind", list, prefix="env.", default=None)
    if wind is None:
        return None
    if len(wind) != ncols:
        r.fail("env.wind", f"expected one number per column ({ncols}), got {len(wind)}")
    if not all(isinstance(w, int) and not isinstance(w, bool) and 0 <= w <= nrows for w in wind):
        r.fail("env.wind", f"expected whole numbers from 0 to {nrows} (the map's height), one per column, got {wind!r}")
    return tuple(wind)


def _cyclic(actions: tuple[str, ...]) -> bool:
    """Neighbours in the list are perpendicular, so slipping to index a±1 means slipping sideways."""
    for a, b in zip(actions, actions[1:] + actions[:1]):
        (da, ea), (db, eb) = DIRECTIONS[a], DIRECTIONS[b]
        if da * db + ea * eb != 0:
            return False
    return True


def _goal_reachable(spec: GridSpec, start: tuple[int, int]) -> bool:
    nrows, ncols = spec.shape
    seen, todo = {start}, deque([start])
    while todo:
        i, j = todo.popleft()
        for di, dj in DIRECTIONS.values():
            ni, nj = i + di, j + dj
            if not (0 <= ni < nrows and 0 <= nj < ncols) or (ni, nj) in seen:
                continue
            cell = spec.legend[spec.rows[ni][nj]]
            if cell.kind == "goal":
                return True
            if cell.kind == "wall" or cell.on_enter not in ("none", TELEPORT):
                continue
            seen.add((ni, nj))
            todo.append((ni, nj))
    return False


def _gym(r: FieldReader, t: dict, light: bool = False) -> GymSpec:
    r.keys("env.", t, ("kind", "id", "kwargs", "discretise"))
    env_id = r.get(t, "id", str, prefix="env.")
    refused = refuse_module_id(env_id)
    if refused:  # before gymnasium sees the id: making it would import the module
        r.fail("env.id", refused)
    kwargs = r.get(t, "kwargs", dict, prefix="env.", default={})
    disc = r.get(t, "discretise", dict, prefix="env.", default={})
    r.keys("env.discretise.", disc, ("bins", "low", "high"))
    def numbers(key: str, kind: type) -> tuple | None:
        value = r.get(disc, key, list, prefix="env.discretise.", default=None)
        if value is None:
            return None
        if not value or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            r.fail(f"env.discretise.{key}", f"expected a list of numbers, got {value!r}")
        if kind is int and not all(isinstance(v, int) and v >= 1 for v in value):
            r.fail(f"env.discretise.{key}", f"expected a list of whole numbers >= 1, got {value!r}")
        return tuple(kind(v) for v in value)
    spec = GymSpec(id=env_id, kwargs=kwargs, bins=numbers("bins", int), low=numbers("low", float), high=numbers("high", float))
    if light:  # gymnasium (and numpy) not yet: the session's build parses the scene again, fully
        return spec
    import gymnasium

    try:
        gymnasium.spec(env_id)
    except Exception:  # gymnasium raises several error types for unknown or deprecated ids
        r.fail("env.id", f"unknown gymnasium id {env_id!r}; expected a registered id such as CartPole-v1")
    try:
        env = gymnasium.make(env_id, **kwargs)
    except Exception as exc:
        r.fail("env.kwargs", f"gymnasium could not make {env_id} with these arguments ({_short(exc)})")
    try:
        if not isinstance(env.action_space, gymnasium.spaces.Discrete):
            r.fail("env.id", f"{env_id} has a {type(env.action_space).__name__} action space; expected a discrete one")
    finally:
        env.close()
    return spec


def _short(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:160] if text else exc.__class__.__name__
