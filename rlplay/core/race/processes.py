"""Worker processes, shared by a race's workers and the playground's single one: started
(spawned), set up (quiet, Ctrl-C left to the parent) and stopped (asked, then ended) one way."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
from typing import Any, Iterator, Sequence

CLOSE_TIMEOUT = 0.4  # seconds the workers get to exit before they are terminated
_semaphores = False  # whether this process made any (a queue): the resource tracker has them to clean up


# multiprocessing and subprocess are imported where used: the playground starts its worker only
# after its first frame, which should not wait for them (3% of the instructions before it).


def spawn_context() -> Any:
    import multiprocessing

    return multiprocessing.get_context("spawn")  # never fork a process that may hold torch's threads


def queue() -> Any:
    """A queue to the workers; its semaphores are the resource tracker's to unlink (end_tracker)."""
    global _semaphores
    _semaphores = True
    return spawn_context().Queue()


@contextlib.contextmanager
def real_stderr() -> Iterator[None]:
    """A UI may have replaced sys.stderr with an object without a real file descriptor, which
    multiprocessing hands to the processes it starts: give it the real one meanwhile."""
    stderr, sys.stderr = sys.stderr, sys.__stderr__ or sys.stderr
    try:
        yield
    finally:
        sys.stderr = stderr


class Child:
    """A plain child process (``subprocess.Popen``) seen through the few ``multiprocessing.Process``
    methods that :func:`stop` and the playground use."""

    def __init__(self, popen: Any) -> None:
        self.popen = popen
        self.pid: int = popen.pid

    @property
    def exitcode(self) -> int | None:
        return self.popen.poll()

    def is_alive(self) -> bool:
        return self.popen.poll() is None

    def join(self, timeout: float | None = None) -> None:
        import subprocess

        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            pass

    def terminate(self) -> None:
        self.popen.terminate()

    def kill(self) -> None:
        self.popen.kill()


def groups_by_session() -> bool:
    """Whether Linux shares the CPU between sessions (autogroup), each one's nice value its own.
    Autogroup applies only to processes in the root CPU cgroup: in any other (a container with a CPU
    limit, a systemd slice with CPU accounting) a worker niced to build the first frame's session
    would stay behind every other process for good, so there it is not niced at all."""
    try:
        with open("/proc/sys/kernel/sched_autogroup_enabled") as fh:
            if fh.read().strip() != "1":
                return False
        with open("/proc/self/cgroup") as fh:
            return in_root_cpu_cgroup(fh.read())
    except OSError:
        return False


def in_root_cpu_cgroup(cgroups: str) -> bool:
    """From /proc/self/cgroup: the CPU controller's cgroup is the root (v1: the `cpu` line; v2 alone:
    the unified `0::` line, whichever controllers it has)."""
    lines = [line.split(":", 2) for line in cgroups.splitlines() if line.count(":") >= 2]
    cpu = [path for _, controllers, path in lines if "cpu" in controllers.split(",")]
    unified = [path for number, controllers, path in lines if number == "0" and controllers == ""]
    paths = cpu or unified
    return bool(paths) and all(path.strip() == "/" for path in paths)


def start_python(code: str, args: Sequence[str], pass_fds: Sequence[int]) -> Child:
    """``python -c code ARGS`` with ``pass_fds`` open in it, its stdin closed (the terminal is the
    parent's). Not multiprocessing's spawn: its machinery (the resource tracker, a process of its
    own; the parent's __main__ run again in the child) cost the playground's start ~0.2 s of CPU.
    ``sys.path`` is the child's own: what it needs of the parent's, the parent sends."""
    import subprocess

    with real_stderr():
        return Child(subprocess.Popen([sys.executable, "-c", code, *args], stdin=subprocess.DEVNULL,
                                      pass_fds=tuple(pass_fds), close_fds=True))


def quiet(nice: int) -> None:
    """In the worker: Ctrl-C reaches the process group and the parent decides; ``nice`` yields the
    CPU to the process that draws; the terminal belongs to the parent, so nothing is printed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if nice:
        try:
            os.nice(nice)
        except OSError:
            pass
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)


def stop(processes: Sequence[Any], timeout: float = CLOSE_TIMEOUT) -> None:
    """Wait up to ``timeout`` for ``processes`` (already asked to close) to end; terminate, then kill, the rest."""
    deadline = time.monotonic() + timeout
    for process in processes:
        process.join(max(deadline - time.monotonic(), 0))
    for process in processes:
        if process.is_alive():
            process.terminate()
            process.join(0.2)
        if process.is_alive():
            process.kill()
            process.join()


def end_tracker() -> None:
    """End multiprocessing's resource tracker, once no process of ours is left and it has nothing to clean up.

    The spawn context starts it with the first worker (each worker is handed its pipe) to unlink
    the named semaphores and shared memory a crashed process leaves behind. The playground's
    worker makes none, and left alone the tracker outlives the app: it ends only when the app's
    own exit closes its pipe. A race's queue holds semaphores, whose unregistering at exit would
    start a new tracker: after a race it is left be.
    """
    multiprocessing = sys.modules.get("multiprocessing")  # never imported: no tracker, no child of its
    if multiprocessing is None or _semaphores or multiprocessing.active_children():
        return
    from multiprocessing import resource_tracker

    try:
        resource_tracker._resource_tracker._stop()  # closes its pipe: it ends at once, and is reaped
    except (AttributeError, OSError, ChildProcessError):
        pass  # another Python's tracker, or none running

