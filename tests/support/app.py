"""A pendant app on a viser server in this process, bound to 127.0.0.1 on a free port, and raw
clients connected to it from its own page."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import viser

from pendant.cell import ProgramStore
from pendant.web import PendantApp

from .wire import RawClient

__all__ = ["running_app", "connect_clients", "wait_until", "settle"]


def wait_until(predicate: Callable[[], bool], timeout: float = 10.0) -> bool:
    """Poll `predicate` every 10 ms until it is true.

    Raises:
        AssertionError: still false after `timeout` [s].
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    raise AssertionError("timed out")


@contextlib.contextmanager
def running_app(
    folder: str | os.PathLike,
    robot,
    program_name: str,
    *,
    text: str | None = None,
    run_loop: bool = True,
    token: str | None = None,
    enabling_switch: bool = False,
) -> Iterator[PendantApp]:
    """A :class:`~pendant.web.PendantApp` (collision meshes) on a viser server bound to
    127.0.0.1 on a free port; closed and stopped on exit.

    Args:
        folder: The programs folder.
        robot: The :class:`pendant.Robot`.
        program_name: The program to open.
        text: Written to the program file first, when given.
        run_loop: Run the control loop on its own thread; off, a test steps it with
            ``app.controller.tick(dt)`` (deterministic).
        token: The access token browsers must present (as ``PENDANT_TOKEN`` sets it; on
            loopback too).
        enabling_switch: T1 motion only while the enabling switch is held, as in the
            product; off for the tests of other features (the switch has its own tests).
    """
    if text is not None:
        (Path(folder) / program_name).write_text(text, encoding="utf-8")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = None
    try:
        app = PendantApp(
            server,
            robot,
            ProgramStore(folder),
            program_name,
            geometry="collision",
            run_loop=run_loop,
            token=token,
        )
        app.controller.enabling_switch = enabling_switch
        app.settle()
        yield app
    finally:
        if app is not None:
            app.close()
        server.stop()


def connect_clients(app: PendantApp, n: int = 1, **kwargs) -> list[RawClient]:
    """`n` clients of `app`'s server from its own page (Origin = Host), each counted as
    connected by the server before this returns. Keyword arguments go to
    :class:`~tests.support.wire.RawClient`."""
    port = app.server.get_port()
    before = len(app.server.get_clients())
    clients = [RawClient(port, origin=f"http://127.0.0.1:{port}", **kwargs) for _ in range(n)]
    wait_until(lambda: len(app.server.get_clients()) >= before + n)
    return clients


def settle(app: PendantApp, dt: float = 0.02):
    """Run the control loop of an app made with ``run_loop=False`` until nothing moves, then
    let its worker finish; the last snapshot."""
    snap = app.controller.run_until_idle(dt=dt)
    app.settle()
    return snap
