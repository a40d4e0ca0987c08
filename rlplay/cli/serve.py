"""``rlplay serve``: the playground in a browser, one process per tab, with textual-serve.

Each browser tab that opens the page gets its own ``rlplay play`` process, running as the person
who started the server, in the served folder with ``RLPLAY_ROOT`` set (see
:mod:`rlplay.core.paths`: typed paths stay inside it, ``module:Env`` ids are refused). The process
is asked to quit when its tab closes, and killed if it has not within a few seconds; stopping
the server ends every tab's process the same way.
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import os
import shlex
import socket
import sys
from pathlib import Path
from typing import Any

from rlplay.core.errors import RlplayError

try:
    from aiohttp import web
    from textual_serve.app_service import AppService
    from textual_serve.server import Server, to_int
except ImportError as exc:
    raise RlplayError(f"rlplay serve needs textual-serve ({exc.name} is missing): pip install 'rlplay[serve]'") from None
from rlplay.core.paths import ROOT_ENV
from rlplay.core.world.scenes import load_scene, resolve, scenes_dir

QUIT_GRACE_S = 5.0  # a tab's process has this long to quit by itself before it is killed
LOOPBACK_NAMES = ("localhost",)


def run(args: Any) -> int:
    root = Path(args.root).resolve()
    if not root.is_dir():
        raise RlplayError(f"--root {args.root}: no such folder")
    if not 1 <= args.port <= 65535:
        raise RlplayError(f"--port {args.port}: expected a port from 1 to 65535")
    check_can_listen(args.host, args.port)  # before saying "serving on": the server says so before it binds
    os.environ[ROOT_ENV] = str(root)  # every tab's process inherits it; this one too, so the check below is the tabs' check
    ref = args.scene or "gridworld"
    load_scene(ref)  # a bad scene fails here, once, not in every tab
    path = resolve(ref)
    tab_scene = ref if path.parent == scenes_dir() else str(path.resolve())  # the tab runs in root, not here
    # -P: the served folder (the tab's working directory) is not on the tab's import path.
    command = f"cd {shlex.quote(str(root))} && exec {shlex.quote(sys.executable)} -P -m rlplay play {shlex.quote(tab_scene)}"
    warning = host_warning(args.host, root)
    if warning:
        print(warning, file=sys.stderr)
    try:
        PlaygroundServer(command, host=args.host, port=args.port, root=root).serve()
    except OSError as exc:  # taken between the check and now
        raise RlplayError(f"--host {args.host} --port {args.port}: cannot listen there ({exc.strerror or exc})") from None
    return 0


def check_can_listen(host: str, port: int) -> None:
    """RlplayError unless ``host:port`` can be bound now (the port free, the address this machine's)."""
    try:
        addresses = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except OSError as exc:
        raise RlplayError(f"--host {host}: not an address of this machine ({exc.strerror or exc})") from None
    for family, kind, proto, _, address in addresses:
        with socket.socket(family, kind, proto) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
            try:
                probe.bind(address)
            except OSError as exc:
                raise RlplayError(f"--host {host} --port {port}: cannot listen there ({exc.strerror or exc})") from None


def host_warning(host: str, root: Path) -> str | None:
    if loopback(host):
        return None
    return (f"warning: serving on {host}: anyone who can reach it gets a playground running as you "
            f"(typed paths kept inside {root}); the default, 127.0.0.1, is this machine only")


def loopback(host: str) -> bool:
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class Tab(AppService):
    """One browser tab's playground process; :meth:`stop` makes sure it has ended."""

    async def run(self) -> None:
        await super().run()
        await self.remote_close()  # the process ended (quit, or failed to start): the page says so

    async def stop(self) -> None:
        process = self._process
        try:  # asks the app to quit and waits for its output to end
            await asyncio.wait_for(super().stop(), QUIT_GRACE_S)
        except TimeoutError:
            pass
        if process is not None and process.returncode is None:
            try:
                await asyncio.wait_for(process.wait(), 1.0)
            except TimeoutError:
                with contextlib.suppress(ProcessLookupError):  # it may end just now
                    process.kill()
                await process.wait()


class PlaygroundServer(Server):
    """textual-serve's server, with tabs that always end, and pages only for this server's own address."""

    def __init__(self, command: str, host: str, port: int, root: Path) -> None:
        url_host = f"[{host}]" if ":" in host else host
        super().__init__(command, host=host, port=port, title="rlplay", public_url=f"http://{url_host}:{port}")
        self.root = root
        self.local_only = loopback(host)
        self.tabs: set[Tab] = set()

    def _refuse(self, request: web.Request, websocket: bool) -> str | None:
        """Why not to answer ``request``, or None.

        Bound to this machine only, the page must be asked for by a local name (a web page
        elsewhere cannot reach it through a name of its own that resolves here); and a
        websocket, which any web page may open, must come from this server's own page.
        """
        if self.local_only and not loopback(request.url.host or ""):
            return "unknown host"
        origin = request.headers.get("Origin")
        if websocket and origin is not None and origin != f"{request.scheme}://{request.host}":
            return "cross-origin websocket"
        return None

    async def handle_index(self, request: web.Request) -> web.StreamResponse:
        if reason := self._refuse(request, websocket=False):
            raise web.HTTPForbidden(text=reason)
        # The page's websocket goes back to the address this browser used (0.0.0.0 is no address).
        self.public_url = f"{request.scheme}://{request.host}"
        return await super().handle_index(request)

    async def handle_websocket(self, request: web.Request) -> web.WebSocketResponse:
        if reason := self._refuse(request, websocket=True):
            raise web.HTTPForbidden(text=reason)
        websocket = web.WebSocketResponse(heartbeat=15)
        await websocket.prepare(request)
        tab = Tab(self.command, write_bytes=websocket.send_bytes, write_str=websocket.send_str,
                  close=websocket.close, download_manager=self.download_manager, debug=self.debug)
        self.tabs.add(tab)
        try:
            await tab.start(to_int(request.query.get("width", "80"), 80), to_int(request.query.get("height", "24"), 24))
            await self._process_messages(websocket, tab)
        finally:
            await tab.stop()
            self.tabs.discard(tab)
            await websocket.close()
        return websocket

    async def on_startup(self, app: web.Application) -> None:
        print(f"rlplay: serving the playground on {self.public_url} (one process per tab, paths kept inside "
              f"{self.root}); ctrl+c stops", flush=True)

    async def on_shutdown(self, app: web.Application) -> None:
        await asyncio.gather(*(tab.stop() for tab in list(self.tabs)))
