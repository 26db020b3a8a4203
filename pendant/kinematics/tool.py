"""The tool: where the TCP is, as a value. A frame of the robot model plus a fixed offset
``T_frame_tcp`` from it, so that ``T_base_tcp = T_base_frame @ T_frame_tcp``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .checks import check_transform

__all__ = ["Tool"]

_EYE4 = np.eye(4)
_EYE4.setflags(write=False)


@dataclass(frozen=True, eq=False)
class Tool:
    """A TCP: a frame of the model and the offset of the TCP from it.

    Equal tools (the same frame, the same offset to the last bit) compare and hash equal,
    so a tool can key a cache.
    """

    frame: str
    """Name of the frame of the robot model the tool is mounted on (e.g. ``tool0``)."""
    T_frame_tcp: np.ndarray = field(default_factory=lambda: _EYE4)
    """(4, 4) offset from that frame to the TCP [m], read-only (identity: the frame itself)."""

    def __post_init__(self):
        if not isinstance(self.frame, str) or not self.frame:
            raise ValueError(f"a tool needs the name of a frame, got {self.frame!r}")
        T = np.array(check_transform(self.T_frame_tcp, "T_frame_tcp"), dtype=float)
        T.setflags(write=False)
        object.__setattr__(self, "T_frame_tcp", T)

    def _key(self) -> tuple[str, bytes]:
        return self.frame, self.T_frame_tcp.tobytes()

    def __eq__(self, other) -> bool:
        return isinstance(other, Tool) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        if np.array_equal(self.T_frame_tcp, _EYE4):
            return f"Tool({self.frame!r})"
        p = self.T_frame_tcp[:3, 3] * 1e3
        return f"Tool({self.frame!r}, offset ({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm)"
