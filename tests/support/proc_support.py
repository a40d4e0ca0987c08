"""The process table from /proc (no psutil): which processes a test started, and whether they live."""

from __future__ import annotations

import os
from pathlib import Path


def children(pid: int) -> dict[int, str]:
    """pid -> start time of each live child of ``pid`` (from /proc, no psutil)."""
    return _where(1, pid)


def group(pgid: int) -> dict[int, str]:
    """pid -> start time of each live process in process group ``pgid`` (a session a test started)."""
    return _where(2, pgid)


def _where(field: int, value: int) -> dict[int, str]:
    """pid -> start time of each live process whose stat ``field`` (1: parent, 2: group) is ``value``."""
    out = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            fields = stat(int(entry))
            if fields and int(fields[field]) == value:
                out[int(entry)] = fields[19]
    return out


def stat(pid: int) -> list[str] | None:
    """/proc/PID/stat's fields after the command name (state first); None if gone or a zombie."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return None if fields[0] in "ZX" else fields


def alive(processes: dict[int, str]) -> list[int]:
    """Those of ``processes`` (pid -> start time) still running; the start time rules out a reused pid."""
    return [pid for pid, start in processes.items() if (f := stat(pid)) and f[19] == start]


def workers(pid: int) -> dict[int, str]:
    """The multiprocessing workers among the children of ``pid`` (not its resource tracker)."""
    out = {}
    for child, start in children(pid).items():
        try:
            command = Path(f"/proc/{child}/cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if "spawn_main" in command:
            out[child] = start
    return out


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""
