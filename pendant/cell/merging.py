"""Three-way merge of program texts, line by line (``merge3``, the merge of Bazaar/Breezy):
an edit made on an older version of a program is combined with what changed since, when the
two touch different lines, and refused where they overlap.
"""

from __future__ import annotations

from dataclasses import dataclass

import merge3

from ..language.text import split_lines

__all__ = ["Merge", "merge_texts"]


@dataclass(frozen=True)
class Merge:
    """The outcome of merging an edit into the current text."""

    text: str | None
    """The merged text, or None when the edit and the changes since overlap."""
    conflicts: tuple[tuple[int, int], ...] = ()
    """(first, last) 1-based lines of the current text that the edit also changes, one pair
    per overlap (last = first - 1 when the overlap is an insertion before line `first`)."""

    @property
    def clean(self) -> bool:
        return self.text is not None


def merge_texts(base: str, ours: str, theirs: str) -> Merge:
    """Merge `ours` (an edit of `base`) into `theirs` (what `base` became meanwhile).

    Lines keep their endings. Where both sides made the same change, it is taken once; where
    they changed the same lines differently (or inserted at the same place), the merge is
    refused and :attr:`Merge.conflicts` says where, in the lines of `theirs`.
    """
    if ours == base:
        return Merge(theirs)
    if theirs == base or theirs == ours:
        return Merge(ours)
    m = merge3.Merge3(split_lines(base), split_lines(ours), split_lines(theirs))
    out: list[str] = []
    conflicts: list[tuple[int, int]] = []
    line = 1  # next line of `theirs`
    for group in m.merge_groups():
        kind = group[0]
        if kind == "conflict":
            _, base_lines, our_lines, their_lines = group
            resolved = _insertion_beside_change(base_lines, our_lines, their_lines)
            if resolved is None:
                conflicts.append((line, line + len(their_lines) - 1))
            else:
                out += resolved
            line += len(their_lines)
            continue
        lines = group[1]
        out += lines
        if kind in ("unchanged", "same", "b"):
            line += len(lines)
    if conflicts:
        return Merge(None, tuple(conflicts))
    return Merge("".join(out))


def _insertion_beside_change(base: list[str], ours: list[str], theirs: list[str]):
    """A region merge3 calls a conflict only because one side inserted lines right before or
    after the lines the other side changed (a taught point added just above an edited
    motion): both, the insertion where it was made. None for a real overlap (the same lines
    changed differently, or both sides inserting at one place)."""
    n = len(base)
    if n == 0:
        return None
    for changed, inserting in ((ours, theirs), (theirs, ours)):
        if len(inserting) > n and inserting[len(inserting) - n :] == base:
            return inserting[: len(inserting) - n] + changed  # inserted before
        if len(inserting) > n and inserting[:n] == base:
            return changed + inserting[n:]  # inserted after
    return None
