"""A sweep's grid: algorithms × every setting's list of values × seeds, one ``rlplay train`` run each.

:class:`SweepSpec` is what ``rlplay sweep`` was asked; :meth:`SweepSpec.expand` turns it into
:class:`~rlplay.core.run.training.RunSpec`\\ s whose ``labels`` are the grid point. A run's id comes
from its labels alone, so the same grid point has the same id (and metrics file name) in every
session, which is what ``--resume`` relies on.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from dataclasses import dataclass, field
from typing import Any, Mapping

from rlplay.core.errors import RlplayError
from rlplay.core.run.training import BUDGET_FIELDS, RunSpec
from rlplay.core.world.scenes import Scene, SceneText, load_scene

MAX_RUNS = 100_000  # a typo such as --seeds 0-9999999 should not build ten million specs
_SAFE = re.compile(r"[^A-Za-z0-9._=+-]")


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep runs. Values are kept as typed; :meth:`check` validates them as ``train`` does."""

    scene_text: SceneText
    algos: tuple[str, ...]
    sets: tuple[tuple[str, str, tuple[str, ...]], ...] = ()  # (hyperparameter, flag as typed, values as typed)
    seeds: tuple[int, ...] = (0,)
    budget: Mapping[str, Any] = field(default_factory=dict)  # BUDGET_FIELDS -> value; missing: the scene's

    @classmethod
    def from_scene(cls, ref: str | Scene, *, algos: tuple[str, ...] = (), **fields: Any) -> "SweepSpec":
        scene = load_scene(ref) if isinstance(ref, str) else ref
        return cls(scene_text=SceneText.of(scene), algos=tuple(algos) or (scene.algo,), **fields)

    def scene(self) -> Scene:
        return self.scene_text.parse()

    def configurations(self) -> list[tuple[str, tuple[tuple[str, str, str], ...]]]:
        """(algo, settings) of every configuration, in grid order: a run per seed each."""
        lists = [values for _, _, values in self.sets]
        return [(algo, tuple((name, flag, value) for (name, flag, _), value in zip(self.sets, values)))
                for algo in self.algos for values in itertools.product(*lists)]

    def expand(self) -> list[RunSpec]:
        """Every run of the grid, configuration by configuration, seeds innermost."""
        budget = {k: v for k, v in self.budget.items() if v is not None}
        runs = []
        for algo, settings in self.configurations():
            for seed in self.seeds:
                labels = {"algo": algo, **{name: value for name, _, value in settings}, "seed": seed}
                runs.append(RunSpec(scene_text=self.scene_text, algo=algo, settings=settings,
                                    seed=seed, labels=labels, **budget))
        return runs

    def check(self) -> list[RunSpec]:
        """Validate every configuration before anything runs (``train``'s one-line errors); the runs."""
        for flag, values in (("--algo", self.algos), ("--seeds", self.seeds),
                             *((flag, values) for _, flag, values in self.sets)):
            _no_repeats(flag, values)
        size = len(self.seeds) * len(self.algos)
        for _, _, values in self.sets:
            size *= len(values)
        if size > MAX_RUNS:
            raise RlplayError(f"--seeds: the grid has {size:,} runs; at most {MAX_RUNS:,}")
        unknown = set(self.budget) - set(BUDGET_FIELDS)
        if unknown:
            raise ValueError(f"not budget fields: {sorted(unknown)}")
        runs = self.expand()
        scene = self.scene()
        for first in runs[::len(self.seeds)]:  # seeds change nothing that check looks at but the seed itself
            first.check(scene)
        return runs

    def identity(self) -> dict[str, Any]:
        """What makes two sweeps the same sweep (kept in sweep.json; --resume compares it)."""
        return {
            "scene": self.scene_text.name,
            "scene_sha256": hashlib.sha256(self.scene_text.text.encode("utf-8")).hexdigest(),
            "algos": list(self.algos),
            "sets": {name: list(values) for name, _, values in self.sets},
            "seeds": list(self.seeds),
            "budget": {k: self.budget[k] for k in BUDGET_FIELDS if self.budget.get(k) is not None},
        }


def run_id(labels: Mapping[str, Any]) -> str:
    """A run's stable id, safe as a file name: ``q-learning__epsilon=0.1__seed=3``.

    Characters a file name should not hold become ``_``, and then a short hash of the exact grid
    point keeps two points that differ only in such characters apart.
    """
    parts = [str(labels["algo"])] + [f"{k}={v}" for k, v in labels.items() if k not in ("algo", "seed")]
    parts.append(f"seed={labels['seed']}")
    readable = "__".join(parts)
    safe = _SAFE.sub("_", readable)
    if safe != readable or len(safe) > 150:
        digest = hashlib.sha256(json.dumps(dict(labels), sort_keys=True).encode()).hexdigest()[:8]
        safe = f"{safe[:140]}-{digest}"
    return safe


def config_labels(labels: Mapping[str, Any]) -> dict[str, Any]:
    """A run's configuration: its labels without the seed."""
    return {k: v for k, v in labels.items() if k != "seed"}


# --- flags ---------------------------------------------------------------------------------
def parse_list(flag: str, text: str) -> tuple[str, ...]:
    """``"0.1,0.2"`` -> ``("0.1", "0.2")``; RlplayError naming ``flag`` for an empty item."""
    items = tuple(item.strip() for item in str(text).split(","))
    if not all(items):
        raise RlplayError(f"{flag}: expected values separated by commas, e.g. 0.1,0.2, got {text!r}")
    return items


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"0-19"``, ``"3,5,8"`` or both (``"0-4,10"``): the seeds, in the order given."""
    seeds: list[int] = []
    for item in parse_list("--seeds", text):
        low, dash, high = item.partition("-")
        try:
            first, last = int(low), int(high if dash else low)
        except ValueError:
            first = last = -1
        if first < 0 or last < first:
            raise RlplayError(f"--seeds: expected whole numbers >= 0 like 0-19 or 3,5,8, got {item!r}")
        if last - first >= MAX_RUNS:
            raise RlplayError(f"--seeds: {item} is more than {MAX_RUNS:,} seeds")
        seeds.extend(range(first, last + 1))
    return tuple(seeds)


def _no_repeats(flag: str, values: tuple) -> None:
    seen = set()
    for value in values:
        if value in seen:
            raise RlplayError(f"{flag}: {value} appears twice")
        seen.add(value)
