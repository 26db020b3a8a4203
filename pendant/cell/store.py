"""The programs folder: the only place the web pendant reads or writes files.

Every name that comes from the UI (a dropdown value, an uploaded file's name, a typed name)
goes through :meth:`ProgramStore.path`, which accepts plain ``*.pnd`` basenames only and
checks that the resolved file is inside the folder (a symlink pointing out is refused).

Nothing here imports viser.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import Refused
from ..storage import save_text_atomic
from .validate import program_file_name

__all__ = ["ProgramStore", "FileStamp", "MAX_PROGRAM_BYTES"]

MAX_PROGRAM_BYTES = 256 * 1024
"""Largest program accepted from an upload or the editor [bytes]."""


@dataclass(frozen=True)
class FileStamp:
    """What identifies one state of a file on disk without reading it: a change of any field
    means the file may have been changed (by us or by another program)."""

    mtime_ns: int
    size: int
    inode: int
    device: int


class ProgramStore:
    """A folder of ``.pnd`` programs.

    Args:
        root: The folder (created if missing).
    """

    def __init__(self, root: str | os.PathLike):
        root = Path(root)
        root.mkdir(parents=True, exist_ok=True)
        self.root = root.resolve()
        """The folder, absolute and resolved."""

    def path(self, name, field: str = "Program") -> Path:
        """The path of program `name` inside the folder.

        Raises:
            Refused: not a plain ``*.pnd`` basename, or it resolves outside the folder.
        """
        name = program_file_name(name, field)
        p = self.root / name
        if p.is_symlink() or (p.exists() and p.resolve().parent != self.root):
            raise Refused(field, f"{name} is a link; only files inside {self.root} are used")
        if p.exists() and not p.is_file():
            raise Refused(field, f"{name} is not a file")
        return p

    def names(self) -> list[str]:
        """The programs in the folder, sorted (links and odd names left out)."""
        out = []
        for p in self.root.iterdir():
            try:
                out.append(self.path(p.name).name)
            except Refused:
                continue
        return sorted(out, key=str.lower)

    def exists(self, name) -> bool:
        return self.path(name).is_file()

    def stamp(self, name) -> FileStamp | None:
        """The :class:`FileStamp` of program `name`, or None when there is no such file."""
        try:
            st = os.stat(self.path(name))
        except (FileNotFoundError, NotADirectoryError):
            return None
        return FileStamp(st.st_mtime_ns, st.st_size, st.st_ino, st.st_dev)

    def read(self, name) -> str:
        """The text of program `name`.

        Raises:
            Refused: invalid name, missing, too large or not UTF-8.
        """
        p = self.path(name)
        try:
            size = p.stat().st_size
        except FileNotFoundError:
            raise Refused("Program", f"{p.name} does not exist in {self.root}") from None
        if size > MAX_PROGRAM_BYTES:
            raise Refused("Program", f"{p.name} is {size} bytes; at most {MAX_PROGRAM_BYTES}")
        try:
            with open(p, encoding="utf-8", newline="") as f:
                return f.read()
        except UnicodeDecodeError:
            raise Refused("Program", f"{p.name} is not UTF-8 text") from None
        except OSError as exc:
            raise Refused("Program", f"cannot read {p.name}: {exc.strerror or exc}") from None

    def write(self, name, text: str, *, field: str = "Save") -> Path:
        """Save `text` as program `name` atomically (the previous version kept as ``.bak``).

        Raises:
            Refused: the folder or the file cannot be written (read-only, full, ...); the
                file on disk is then as it was.
        """
        check_text(text)
        p = self.path(name)
        try:
            save_text_atomic(p, text)
        except OSError as exc:
            reason = exc.strerror or str(exc)
            raise Refused(
                field,
                f"cannot write {p.name} in {self.root}: {reason}. Nothing was changed: the "
                "file on disk is as it was",
            ) from None
        return p

    def unused_name(self, name) -> str:
        """`name` if no program has it, else ``stem-2.pnd``, ``stem-3.pnd``, ..."""
        name = program_file_name(name)
        if not (self.root / name).exists():
            return name
        stem = name[: -len(".pnd")]
        for k in range(2, 1000):
            candidate = program_file_name(f"{stem[:54]}-{k}.pnd")
            if not (self.root / candidate).exists():
                return candidate
        raise Refused("Program", f"too many programs named like {name}")


def check_text(text) -> str:
    """`text` if it can be a program: a string of at most :data:`MAX_PROGRAM_BYTES` without
    NUL characters.

    Raises:
        Refused: otherwise.
    """
    if not isinstance(text, str):
        raise Refused("Program text", "expected text")
    if len(text.encode("utf-8", errors="replace")) > MAX_PROGRAM_BYTES:
        raise Refused("Program text", f"longer than {MAX_PROGRAM_BYTES} bytes")
    if "\x00" in text:
        raise Refused("Program text", "contains NUL characters")
    return text
