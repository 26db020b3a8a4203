"""``pendant serve`` in a subprocess, stopped by its own process id, and the addresses a test
may bind it to."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

__all__ = ["ServeProcess", "non_loopback_address"]

READY = re.compile(r"ready at (http://\S+)")


def non_loopback_address() -> str | None:
    """An IPv4 address of this machine that is not a loopback one (the interface of its
    default route), or None. Connecting a UDP socket sends nothing: it only picks the
    interface a packet would leave by."""
    for probe in ("192.0.2.1", "10.255.255.255", "198.51.100.1"):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            try:
                s.connect((probe, 9))
            except OSError:
                continue
            address = s.getsockname()[0]
        if not address.startswith("127.") and address != "0.0.0.0":
            try:  # really ours: it can be bound
                with socket.socket() as t:
                    t.bind((address, 0))
            except OSError:
                continue
            return address
    return None


class ServeProcess:
    """``pendant serve PROGRAM --host HOST --port 0``, once it has printed that it is ready.

    Args:
        program: The program file.
        host: The interface to bind.
        env: Extra environment variables (``PENDANT_TOKEN``).
        timeout: For the ready line [s].
        meshes: ``PENDANT_MESHES``: the robot's collision meshes (light, for software
            rendering) or its visual ones.
        robot: ``--robot``, or None for the program's.
    """

    def __init__(
        self,
        program: Path,
        *,
        host: str,
        env: dict | None = None,
        timeout: float = 60.0,
        meshes: str = "collision",
        robot: str | None = None,
    ):
        self.program = program
        environ = dict(os.environ, PENDANT_MESHES=meshes, PYTHONUNBUFFERED="1")
        environ.pop("PENDANT_TOKEN", None)
        environ.update(env or {})
        cmd = [sys.executable, "-m", "pendant", "serve", str(program), "--host", host]
        if robot:
            cmd += ["--robot", robot]
        t_start = time.perf_counter()
        self.proc = subprocess.Popen(
            [*cmd, "--port", "0"],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=environ,
        )
        self.lines: list[str] = []
        """Everything the server printed (stdout and stderr)."""
        self.url: str | None = None
        """The address it printed when ready."""
        self.ready_after: float | None = None
        """[s] from the start of the process to its ready line."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line)
            m = READY.search(line)
            if m:
                self.url = m.group(1)
                self.ready_after = time.perf_counter() - t_start
                break
        if self.url is None:
            self.stop()
            raise RuntimeError("pendant serve did not start:\n" + "".join(self.lines))
        self.port = int(re.match(r"http://(?:\[[^\]]+\]|[^:/]+):(\d+)/", self.url).group(1))
        self._drain = threading.Thread(target=self._read, daemon=True)
        self._drain.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)

    def output(self) -> str:
        return "".join(self.lines)

    def stop(self) -> int:
        """SIGTERM (SIGKILL after 10 s) to this process only; its exit status."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        if getattr(self, "_drain", None) is not None:
            self._drain.join(timeout=5)
        return self.proc.returncode
