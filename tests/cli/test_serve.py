"""`rlplay serve`'s server without a browser: the host warning, and a tab's process that will not quit."""

from __future__ import annotations

import asyncio
import socket
import subprocess
import sys
import time
from pathlib import Path

from proc_support import stat
from textual_serve.download_manager import DownloadManager

from rlplay.cli import main
from rlplay.cli import serve as cli_serve


def test_serving_anywhere_but_this_machine_warns():
    assert cli_serve.host_warning("127.0.0.1", Path("/srv")) is None
    assert cli_serve.host_warning("localhost", Path("/srv")) is None
    assert cli_serve.host_warning("::1", Path("/srv")) is None
    for host in ("0.0.0.0", "192.168.1.10", "::", "my-laptop.local"):
        warning = cli_serve.host_warning(host, Path("/srv"))
        assert warning and warning.startswith(f"warning: serving on {host}") and "running as you" in warning


def test_a_tab_process_that_ignores_quit_is_killed(monkeypatch, tmp_path):
    monkeypatch.setattr(cli_serve, "QUIT_GRACE_S", 0.3)
    pid_file = tmp_path / "pid"
    # Says it is a Textual app, then ignores the quit message and SIGTERM alike.
    command = f"echo $$ > {pid_file}; trap '' TERM; echo __GANGLION__; exec sleep 60"

    async def open_and_close() -> tuple[int, float]:
        async def ignore(*_) -> None:
            return None

        tab = cli_serve.Tab(command, write_bytes=ignore, write_str=ignore, close=ignore, download_manager=DownloadManager())
        await tab.start(80, 24)
        while not pid_file.exists() or not pid_file.read_text().strip():
            await asyncio.sleep(0.02)
        pid = int(pid_file.read_text())
        started = time.monotonic()
        await tab.stop()
        return pid, time.monotonic() - started

    pid, took = asyncio.run(open_and_close())
    assert stat(pid) is None  # ended (and reaped)
    assert took < 3.0


def test_a_port_that_cannot_be_listened_on_is_one_line_and_status_2(tmp_path, capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["serve", "--root", str(tmp_path), "--port", str(port)]) == 2
    assert capsys.readouterr().err == f"error: --host 127.0.0.1 --port {port}: cannot listen there (Address already in use)\n"
    assert main(["serve", "--root", str(tmp_path), "--port", "70000"]) == 2
    assert "expected a port from 1 to 65535" in capsys.readouterr().err


def test_a_tab_process_ends_when_the_server_is_killed(tmp_path):
    # A stand-in server (python) starts a tab's process the way `rlplay play` does when served,
    # then dies by SIGKILL, which it cannot catch: the tab still gets SIGTERM from Linux.
    tab = "from rlplay.cli.play import _end_with_server; import time; _end_with_server(); print(flush=True); time.sleep(30)"
    server = ("import subprocess, sys; p = subprocess.Popen([sys.executable, '-c', sys.argv[1]], stdout=subprocess.PIPE);"
              "p.stdout.readline(); print(p.pid, flush=True); import time; time.sleep(30)")
    stand_in = subprocess.Popen([sys.executable, "-c", server, tab], stdout=subprocess.PIPE, text=True)
    try:
        pid = int(stand_in.stdout.readline())
        assert stat(pid) is not None
        stand_in.kill()
        stand_in.wait()
        deadline = time.monotonic() + 5
        while stat(pid) is not None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert stat(pid) is None
    finally:
        stand_in.kill()
        stand_in.wait()
