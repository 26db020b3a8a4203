"""The pendant's headless state: one robot, its program document and the control loop that
moves it, shared by every browser; jogging, the programs folder, and the checks of every
value a front end sends. Nothing here imports viser: :mod:`pendant.web` presents it."""

from __future__ import annotations

from .controller import MODE_DESCRIPTIONS, MODES, Controller, Notice, Snapshot
from .document import ProgramDocument, next_name, uses_of
from .jogging import JOG_AXES, JogSpeeds
from .session import ProgramChange, Session
from .store import MAX_PROGRAM_BYTES, ProgramStore, check_text

__all__ = [
    "JOG_AXES",
    "MAX_PROGRAM_BYTES",
    "MODES",
    "MODE_DESCRIPTIONS",
    "Controller",
    "JogSpeeds",
    "Notice",
    "ProgramChange",
    "ProgramDocument",
    "ProgramStore",
    "Session",
    "Snapshot",
    "check_text",
    "next_name",
    "uses_of",
]
