"""A progress line for long checks, on a terminal only: ``[37/1000] programs/x.pnd``
rewritten in place on stderr, cleared at the end. Never in a pipe, a file or a CI log."""

from __future__ import annotations

import os
import shutil
import sys
from typing import TextIO

__all__ = ["TerminalProgress", "wants_progress"]


def wants_progress(stream: TextIO, environ=None) -> bool:
    """Whether `stream` is a terminal a person watches: a TTY, outside CI (``CI`` unset,
    empty, ``0`` or ``false``, as CI services set ``CI=true``)."""
    env = os.environ if environ is None else environ
    if env.get("CI", "").strip().lower() not in ("", "0", "false", "no"):
        return False
    try:
        return stream.isatty()
    except (AttributeError, ValueError, OSError):  # no isatty, or a closed stream
        return False


class TerminalProgress:
    """Call with (done, total, path) as each program is checked; :meth:`clear` at the end.
    Writes nothing when `stream` is not a terminal a person watches (:func:`wants_progress`).
    Best effort: a stream that cannot be written is given up, silently."""

    def __init__(self, stream: TextIO | None = None, *, enabled: bool | None = None):
        self.stream = sys.stderr if stream is None else stream
        self.enabled = wants_progress(self.stream) if enabled is None else enabled
        self._shown = False

    def __call__(self, done: int, total: int, path: str) -> None:
        if not self.enabled:
            return
        width = shutil.get_terminal_size().columns
        text = f"[{done}/{total}] {path}"
        # one line, never wrapped (a wrapped line cannot be rewritten with \r)
        text = text.encode("ascii", "backslashreplace").decode("ascii")[: max(10, width - 1)]
        self._write(f"\r\x1b[K{text}")
        self._shown = True

    def clear(self) -> None:
        """Erase the line (the reports follow on a clean line)."""
        if self.enabled and self._shown:
            self._write("\r\x1b[K")
            self._shown = False

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False
