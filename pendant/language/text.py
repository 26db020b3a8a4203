"""Lines of program text: split with their endings (LF, CRLF or CR) kept, so that joining them
gives the text back byte for byte. It imports nothing of pendant."""

from __future__ import annotations

import re
from collections.abc import Iterable

__all__ = ["LINE_ENDINGS", "split_lines", "split_ending", "dominant_ending", "code_part"]

LINE_ENDINGS = ("\r\n", "\n", "\r")
"""The endings that end a line, CRLF first (it ends in LF)."""

_LINE_BREAK = re.compile(r"\r\n|\n|\r")


def split_lines(text: str) -> list[str]:
    """The lines of `text`, each with its ending, so that ``"".join(split_lines(text)) ==
    text``. Only LF, CRLF and CR end a line (unlike :meth:`str.splitlines`, which also breaks
    at form feeds and Unicode separators that editors show inline)."""
    out, start = [], 0
    for m in _LINE_BREAK.finditer(text):
        out.append(text[start : m.end()])
        start = m.end()
    if start < len(text):
        out.append(text[start:])
    return out


def split_ending(line: str) -> tuple[str, str]:
    """`line` split into its body and its ending ('' for a last line without one)."""
    for ending in LINE_ENDINGS:
        if line.endswith(ending):
            return line[: -len(ending)], ending
    return line, ""


def dominant_ending(lines: Iterable[str]) -> str:
    """The most common line ending of `lines` (LF when there is none, or on a tie)."""
    counts = {"\n": 0, "\r\n": 0, "\r": 0}
    for line in lines:
        ending = split_ending(line)[1]
        if ending:
            counts[ending] += 1
    return max(counts, key=lambda e: (counts[e], e == "\n"))


def code_part(line: str) -> str:
    """`line` up to its comment (``#`` to the end of the line), or all of it."""
    i = line.find("#")
    return line if i < 0 else line[:i]
