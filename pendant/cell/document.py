"""The program open in the pendant, and every change the operator makes to it.

Each change (teach, touch-up, rename, delete, edited text, upload) is written to the program
file at once and atomically (:func:`pendant.storage.save_text_atomic`), so nothing is lost on
reload or crash. Before changing the file, the document re-reads it: an edit made meanwhile by
another tool is kept, not overwritten.

Nothing here imports viser.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable, Iterable
from typing import Literal

from ..errors import Refused
from ..language import Motion, Program, editing, parse_program
from .store import MAX_PROGRAM_BYTES, ProgramStore, check_text
from .validate import point_name

__all__ = ["ProgramDocument"]


class ProgramDocument:
    """The open program: its file name in the store, its text and its parse.

    Thread-safe: every method holds the document's lock. Subscribers are called with the new
    :class:`~pendant.language.Program` after every change, outside the lock.

    Args:
        store: The programs folder.
        name: The program's file name. When the file does not exist the document starts
            empty (a ``ROBOT`` line only) and the file is created at the first change.
        robot_name: Written in the ``ROBOT`` line of a new program.
    """

    def __init__(self, store: ProgramStore, name: str, *, robot_name: str):
        self.store = store
        self._robot_name = robot_name
        self._lock = threading.RLock()
        self._subscribers: list[Callable[[Program], None]] = []
        self._name = store.path(name).name
        self._program = self._load(self._name)

    # ------------------------------------------------------------ reading
    @property
    def name(self) -> str:
        """File name of the open program (e.g. ``demo.pnd``)."""
        return self._name

    @property
    def program(self) -> Program:
        """The parsed program (its ``text`` is the file's content)."""
        return self._program

    @property
    def saved(self) -> bool:
        """True when the program exists as a file."""
        return self.store.path(self._name).is_file()

    def subscribe(self, callback: Callable[[Program], None]) -> None:
        self._subscribers.append(callback)

    def _new_text(self) -> str:
        return f"# program created by the pendant\nROBOT {self._robot_name}\n"

    def _load(self, name: str) -> Program:
        p = self.store.path(name)
        text = self.store.read(name) if p.is_file() else self._new_text()
        return parse_program(text, p)

    def _fresh(self) -> Program:
        """The program as it is on disk now (another tool may have changed it)."""
        p = self.store.path(self._name)
        if p.is_file():
            text = self.store.read(self._name)
            if text != self._program.text:
                self._program = parse_program(text, p)
        return self._program

    def _commit(self, text: str) -> Program:
        p = self.store.write(self._name, text)
        self._program = parse_program(text, p)
        return self._program

    def _publish(self, program: Program) -> None:
        for cb in list(self._subscribers):
            cb(program)

    # ------------------------------------------------------------ opening
    def open(self, name) -> Program:
        """Open program `name` of the store (a new, empty one when it does not exist)."""
        with self._lock:
            name = self.store.path(name).name
            program = self._load(name)
            self._name, self._program = name, program
        self._publish(program)
        return program

    def create(self, name) -> Program:
        """Create a new, empty program `name` in the store and open it.

        Raises:
            Refused: an invalid name, or a program of that name exists.
        """
        with self._lock:
            p = self.store.path(name, "New program")
            if p.exists():
                raise Refused("New program", f"{p.name} exists: pick it in the list")
            text = self._new_text()
            self.store.write(p.name, text)
            self._name = p.name
            program = self._program = parse_program(text, p)
        self._publish(program)
        return program

    def upload(self, filename, content: bytes) -> str:
        """Store an uploaded program under its own name (``-2``, ``-3``... appended when that
        name is taken) and open it. Returns the name used.

        Raises:
            Refused: a name that is not a plain ``*.pnd`` basename, too large, not UTF-8.
        """
        if not isinstance(content, bytes | bytearray):
            raise Refused("Upload", "expected file content")
        if len(content) > MAX_PROGRAM_BYTES:
            raise Refused(
                "Upload", f"the file has {len(content)} bytes; at most {MAX_PROGRAM_BYTES}"
            )
        try:
            text = bytes(content).decode("utf-8")
        except UnicodeDecodeError:
            raise Refused("Upload", "the file is not UTF-8 text") from None
        check_text(text)
        with self._lock:
            name = self.store.unused_name(self.store.path(filename, "Upload").name)
            self.store.write(name, text)
            self._name = name
            program = self._program = parse_program(text, self.store.path(name))
        self._publish(program)
        return name

    # ------------------------------------------------------------ changes
    def set_text(self, text) -> Program:
        """Replace the whole text (the editor's Save)."""
        check_text(text)
        with self._lock:
            program = self._commit(text)
        self._publish(program)
        return program

    def teach(
        self, name, joint_values_deg_mm: Iterable[float], *, touch_up: bool = False
    ) -> Literal["added", "touched-up"]:
        """Store joint values [deg or mm] as point `name`: a new POINT line when the name is
        new; the existing line rewritten when `touch_up` is True.

        Raises:
            Refused: an invalid name, or an existing name without `touch_up`.
        """
        name = point_name(name)
        values = [float(v) for v in joint_values_deg_mm]
        with self._lock:
            program = self._fresh()
            exists = name in program.points
            if exists and not touch_up:
                raise Refused(
                    "Teach point",
                    f"{name} exists (line {program.points[name].line}); "
                    "confirm the touch-up to replace it",
                )
            program = self._commit(editing.with_point(program, name, values))
        self._publish(program)
        return "touched-up" if exists else "added"

    def rename(self, old, new) -> Program:
        """Rename point `old` to `new` everywhere the program uses it."""
        old, new = point_name(old, "Point"), point_name(new, "New name")
        with self._lock:
            program = self._fresh()
            if old not in program.points:
                raise Refused("Point", f"{old} is not a point of {self._name}")
            if new in program.points:
                raise Refused("New name", f"{new} exists already (line {program.points[new].line})")
            program = self._commit(editing.with_point_renamed(program, old, new))
        self._publish(program)
        return program

    def delete(self, name) -> Program:
        """Delete point `name`.

        Raises:
            Refused: the point does not exist, or motions still use it.
        """
        name = point_name(name, "Point")
        with self._lock:
            program = self._fresh()
            if name not in program.points:
                raise Refused("Point", f"{name} is not a point of {self._name}")
            users = uses_of(program, name)
            if users:
                raise Refused(
                    "Delete",
                    f"{name} is used on line{'s' if len(users) > 1 else ''} "
                    f"{', '.join(map(str, users))}: change those motions first",
                )
            program = self._commit(editing.without_point(program, name))
        self._publish(program)
        return program

    def suggest_point_name(self) -> str:
        """The first of p1, p2, ... that the program does not define."""
        taken = set(self._program.points)
        k = 1
        while f"p{k}" in taken:
            k += 1
        return f"p{k}"


def uses_of(program: Program, name: str) -> list[int]:
    """Lines of the motions that target point `name`."""
    return sorted(
        {
            s.line
            for s in program.statements
            if isinstance(s, Motion)
            for t in s.targets
            if t.name == name
        }
    )


def next_name(name: str, taken: Iterable[str]) -> str:
    """The name after `name` for teaching a series: ``p7`` -> ``p8`` (skipping taken ones)."""
    taken = set(taken)
    m = re.fullmatch(r"(.*?)(\d+)", name)
    stem, k = (m.group(1), int(m.group(2)) + 1) if m else (name + "_", 2)
    while f"{stem}{k}" in taken:
        k += 1
    return f"{stem}{k}"
