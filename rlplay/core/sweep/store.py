"""A sweep's ``--out`` folder: what it is (sweep.json), what has finished (runs.jsonl), the metrics.

Every write is atomic against a crash or Ctrl-C of this process: a metrics file is written to a
temporary file in the same folder and renamed into place, then its run's line is appended to
runs.jsonl in one write. A torn last line (a crash in that write) is dropped on ``--resume`` and
that run runs again. Only the driver writes here, so the folder need exist on one machine only.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

from rlplay.core.errors import RlplayError
from rlplay.core.paths import write_atomic

IDENTITY, RUNS, SUMMARY, METRICS = "sweep.json", "runs.jsonl", "summary.csv", "metrics"


class SweepDir:
    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)

    def open(self, identity: Mapping[str, Any], *, resume: bool) -> dict[str, dict]:
        """:meth:`check`, then :meth:`create` where the folder holds no sweep yet."""
        records = self.check(identity, resume=resume)
        self.create(identity)
        return records

    def check(self, identity: Mapping[str, Any], *, resume: bool) -> dict[str, dict]:
        """The runs already recorded, by id, if this folder may hold this sweep; writes nothing.

        Refuses (RlplayError) a folder of another sweep, or, without ``resume``, any sweep's folder.
        """
        where = f"--out {self.path}"
        if self.path.exists() and not self.path.is_dir():
            raise RlplayError(f"{where}: not a folder")
        marker = self.path / IDENTITY
        if marker.is_file():
            if not resume:
                raise RlplayError(f"{where}: already holds a sweep; add --resume to carry it on, or choose another --out")
            try:
                theirs = json.loads(marker.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise RlplayError(f"{where}: cannot read {IDENTITY} ({exc})") from None
            difference = _difference(theirs, identity)
            if difference:
                raise RlplayError(f"--resume: {self.path} holds a different sweep: {difference}; "
                                  "use the same scene and flags, or another --out")
            return self.records()
        if self.path.is_dir() and any(self.path.iterdir()):
            raise RlplayError(f"{where}: the folder is not empty and holds no sweep; choose a new or empty folder")
        return {}

    def create(self, identity: Mapping[str, Any]) -> None:
        """Make the folder and its sweep.json, unless they are there already."""
        marker = self.path / IDENTITY
        if marker.is_file():
            return
        try:
            (self.path / METRICS).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RlplayError(f"--out {self.path}: cannot create the folder ({exc.strerror})") from None
        write_atomic(marker, json.dumps(dict(identity), indent=2) + "\n")

    def records(self) -> dict[str, dict]:
        """Every recorded run, by id (a later line for the same id wins); a torn last line is cut off."""
        path = self.path / RUNS
        if not path.is_file():
            return {}
        data = path.read_bytes()
        if data and not data.endswith(b"\n"):  # a crash mid-append: that run never finished writing
            data = data[: data.rfind(b"\n") + 1]
            with open(path, "r+b") as f:
                f.truncate(len(data))
        out: dict[str, dict] = {}
        for line in data.decode("utf-8").splitlines():
            if line.strip():
                record = json.loads(line)
                out[record["run_id"]] = record
        return out

    def add(self, record: dict[str, Any], metrics: bytes | None) -> dict[str, Any]:
        """Record a finished run: its metrics file first, then its line; the line as written."""
        record = dict(record)
        if metrics is not None:
            relative = f"{METRICS}/{record['run_id']}.jsonl"
            write_atomic(self.path / relative, metrics)
            record["metrics"] = relative
        line = (json.dumps(record) + "\n").encode("utf-8")
        fd = os.open(self.path / RUNS, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line)  # one write of one whole line: O_APPEND never interleaves or splits it
        finally:
            os.close(fd)
        return record

    def metrics_text(self, record: Mapping[str, Any]) -> str | None:
        relative = record.get("metrics")
        if not relative:
            return None
        try:
            return (self.path / relative).read_text(encoding="utf-8")
        except OSError:
            return None

    def write_summary(self, header: list[str], rows: Iterable[list[Any]]) -> Path:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(["" if v is None else v for v in row] for row in rows)
        path = self.path / SUMMARY
        write_atomic(path, buffer.getvalue())
        return path


def _difference(theirs: Mapping[str, Any], ours: Mapping[str, Any]) -> str | None:
    """The first field in which two sweeps' identities differ, said plainly; None if they match."""
    for key in ours:
        if theirs.get(key) != ours[key]:
            if key == "scene_sha256":
                return "the scene's text has changed since"
            return f"{key} {_brief(theirs.get(key))} there, {_brief(ours[key])} here"
    return None


def _brief(value: Any) -> str:
    if isinstance(value, list) and len(value) > 1 and all(isinstance(v, int) for v in value) \
            and value == list(range(value[0], value[0] + len(value))):
        return f"{value[0]}-{value[-1]}"  # seeds 0-19, not twenty numbers
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
