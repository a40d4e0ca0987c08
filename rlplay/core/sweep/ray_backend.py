"""The Ray backend: the same :func:`~rlplay.core.sweep.jobs.run_one` as Ray tasks, one CPU each.

``ray.init(address=...)`` joins an existing cluster; with no address a local Ray starts with
``workers`` CPUs and stops at the end. What a task is sent is the RunSpec (the scene's TOML
text, the settings as typed, the seed, the budget) and what it returns is the summary and the
metrics file's bytes: no path on the driver's disk is needed anywhere else. Each node must have
the same rlplay installed (the task function is found by name there, and the same code is what
makes the same seed give the same bytes).
"""

from __future__ import annotations

import logging
import os
import socket
from pathlib import Path
from typing import Any

from rlplay.core.errors import RlplayError
from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.jobs import Outcome, failed, run_one

INSTALL_HINT = "pip install 'rlplay[ray]'"
# Ray 2.60's `ray start` turns token authentication on and writes the token here; a client sends
# it only with RAY_AUTH_MODE=token (ray.init joining a cluster does not look for it by itself).
AUTH_FIX = ("copy the head's ~/.ray/auth_token to this machine (or set RAY_AUTH_TOKEN) and "
            "run with RAY_AUTH_MODE=token")


def token_found() -> bool:
    """A Ray token is at hand: RAY_AUTH_TOKEN, the file RAY_AUTH_TOKEN_PATH names, or ~/.ray/auth_token."""
    if os.environ.get("RAY_AUTH_TOKEN"):
        return True
    path = Path(os.environ.get("RAY_AUTH_TOKEN_PATH") or Path.home() / ".ray" / "auth_token")
    try:
        return bool(path.read_text(encoding="utf-8").strip())
    except OSError:
        return False


def send_token_if_found() -> bool:
    """Join a cluster as `ray start` set it up: with RAY_AUTH_MODE unset and a token at hand, send
    it (RAY_AUTH_MODE=token, inherited by the driver's processes). True: a token is sent."""
    mode = os.environ.get("RAY_AUTH_MODE")
    if mode is None and token_found():
        os.environ["RAY_AUTH_MODE"] = mode = "token"
    return (mode or "").lower() == "token"


def import_ray(address: str | None = None) -> Any:
    """Ray, imported; joining ``address``, a token at hand is sent (set before Ray reads its config)."""
    if address:
        send_token_if_found()
    try:
        import ray
    except ImportError:
        raise RlplayError(f"--backend ray: Ray is not installed; install it with {INSTALL_HINT}") from None
    return ray


class RayBackend:
    name = "ray"

    def __init__(self, workers: int, address: str | None = None) -> None:
        ray = self._ray = import_ray(address)
        sent = (os.environ.get("RAY_AUTH_MODE") or "").lower() == "token"
        self._owns = not ray.is_initialized()  # a caller's own ray.init (tests, notebooks) is kept
        if self._owns:
            if address:
                _reachable(address)
            try:
                ray.init(address=address or "local", num_cpus=None if address else workers,  # "local": never a stray cluster
                         include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR)
            except Exception as exc:  # an address nobody answers at, a cluster that refuses us
                flag = f"--ray-address {address}" if address else "--backend ray"
                text = " ".join(str(exc).split())
                if address and ("auth" in text.lower() or "Failed to connect" in text):
                    why = "the token sent was refused" if sent else "no token was sent"
                    raise RlplayError(f"{flag}: cannot join the Ray cluster; if it uses token authentication "
                                      f"(Ray 2.60's `ray start` does by default), {why}: {AUTH_FIX}") from None
                raise RlplayError(f"{flag}: cannot start Ray ({text})") from None
        self.slots = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._task = ray.remote(num_cpus=1)(run_one)
        self._in_flight: dict[Any, RunSpec] = {}
        self._cancelled = False

    def submit(self, spec: RunSpec) -> None:
        self._in_flight[self._task.remote(spec)] = spec

    def finished(self, timeout: float) -> list[tuple[RunSpec, Outcome | None]]:
        ray = self._ray
        refs = list(self._in_flight)
        if not refs:
            return []
        ready, _ = ray.wait(refs, num_returns=1, timeout=timeout)
        if ready:  # and whatever else is done by now
            ready, _ = ray.wait(refs, num_returns=len(refs), timeout=0)
        out: list[tuple[RunSpec, Outcome | None]] = []
        for ref in ready:
            spec = self._in_flight.pop(ref)
            try:
                out.append((spec, ray.get(ref)))
            except ray.exceptions.RayError as exc:  # cancelled, or the worker or its node died
                out.append((spec, None if self._cancelled else failed(spec, exc)))
        return out

    def cancel(self) -> None:
        self._cancelled = True
        for ref in self._in_flight:
            self._ray.cancel(ref, force=True)  # force: kill the worker; a run can't be stopped softly here

    def close(self, abort: bool = False) -> None:
        if abort or self._cancelled:
            for ref in self._in_flight:
                self._ray.cancel(ref, force=True)
        if self._owns:
            self._ray.shutdown()


def _reachable(address: str) -> None:
    """Fail in a second, not after minutes of Ray's retries, when nothing listens at HOST:PORT."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        return  # "auto" and the like: Ray finds the cluster itself
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise RlplayError(f"--ray-address {address}: nothing answers there ({exc.strerror or exc})") from None
