"""Plumbing shared by every panel: guarded callbacks, notifications, quiet updates.

* :meth:`Ui.callback` wraps a GUI callback so that an exception never escapes into viser's
  thread pool: a :class:`~pendant.errors.Refused` becomes a yellow notification that
  says why, any other error a red one (with the traceback printed on the server).
* :meth:`Ui.quiet` marks updates the server makes itself (showing the robot's joint values
  on the sliders, say): setting ``handle.value`` from Python calls the handle's callbacks
  synchronously, and a quiet update must not be taken for operator input.
"""

from __future__ import annotations

import functools
import threading
import time
import traceback
import warnings
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import viser

from ..errors import PendantError, Refused

__all__ = ["Ui", "Notification"]

_COLORS = {"info": "blue", "success": "green", "warning": "yellow", "error": "red"}
_AUTO_CLOSE = {"info": 4.0, "success": 4.0, "warning": 7.0, "error": 12.0}


@dataclass(frozen=True)
class Notification:
    """A notification the pendant showed (kept for tests and the server log)."""

    level: str
    title: str
    body: str
    client_id: int | None
    """The browser it was shown to, or None for every browser."""


class Ui:
    """Callback guard and notifications for one viser server."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self.log: deque[Notification] = deque(maxlen=500)
        """The latest notifications, oldest first."""
        self._tls = threading.local()
        self._recent: dict[tuple, float] = {}
        self._recent_lock = threading.Lock()

    # ------------------------------------------------------------ quiet updates
    @contextmanager
    def quiet(self) -> Iterator[None]:
        """Updates made inside this context do not count as operator input."""
        depth = getattr(self._tls, "quiet", 0)
        self._tls.quiet = depth + 1
        try:
            yield
        finally:
            self._tls.quiet = depth

    @property
    def is_quiet(self) -> bool:
        return getattr(self._tls, "quiet", 0) > 0

    def show(self, handle, value) -> None:
        """Set a handle's value as the server (no callback acts on it)."""
        with self.quiet():
            handle.value = value

    # ------------------------------------------------------------ callbacks
    def callback(self, func: Callable[[viser.GuiEvent], None]) -> Callable:
        """Guard a GUI callback: refusals and errors become notifications to the browser
        that caused them; quiet updates are ignored."""

        @functools.wraps(func)
        def guarded(event):
            if self.is_quiet:
                return
            client = getattr(event, "client", None)
            try:
                func(event)
            except Refused as exc:
                self.notify("Not done", str(exc), level="warning", client=client)
            except PendantError as exc:
                self.notify("Error", str(exc), level="error", client=client)
            except Exception as exc:
                traceback.print_exc()
                self.notify(
                    f"Internal error ({func.__name__})",
                    f"{type(exc).__name__}: {exc}. The pendant keeps running.",
                    level="error",
                    client=client,
                )

        return guarded

    def guard(self, func: Callable[[], None], *, client=None) -> None:
        """Run `func` now with the same protection as :meth:`callback`."""
        self.callback(lambda _event: func())(_Event(client))

    # ------------------------------------------------------------ notifications
    def notify(self, title: str, body: str, *, level: str = "info", client=None) -> None:
        """Show a notification to `client`, or to every browser when `client` is None.
        The same message to the same browser is shown at most once per 2 seconds (a gizmo
        dragged out of reach would otherwise flood the screen)."""
        cid = None if client is None else client.client_id
        key = (cid, level, title, body)
        now = time.monotonic()
        with self._recent_lock:
            if now - self._recent.get(key, -1e9) < 2.0:
                return
            self._recent[key] = now
            if len(self._recent) > 200:
                self._recent = {k: t for k, t in self._recent.items() if now - t < 2.0}
        self.log.append(Notification(level, title, body, cid))
        clients = self.server.get_clients()
        # a browser that has gone away is not told (viser warns of a message queued for it)
        targets = list(clients.values()) if client is None else [client]
        targets = [c for c in targets if c.client_id in clients]
        for c in targets:
            try:
                with warnings.catch_warnings():
                    # it may still go between the check above and the send: not a problem
                    warnings.filterwarnings("ignore", "Queued a .* on a closed connection")
                    c.add_notification(
                        title,
                        body,
                        color=_COLORS.get(level, "blue"),
                        auto_close_seconds=_AUTO_CLOSE.get(level, 5.0),
                    )
            except Exception:  # a browser that just went away
                pass


@dataclass
class _Event:
    client: object = None
    client_id: int | None = None
