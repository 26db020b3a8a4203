"""A planned motion checked against its work cell: 'collision' (a link or the tool touches a
cell object, or two links of the arm touch) and 'clearance' (closer to a cell object than the
cell's margin), each with the pair, the depth or the distance, and the time in the motion.

The motion's joint path is swept by :meth:`pendant.workcell.CollisionModel.sweep`
(conservative advancement: nothing slips between samples); a PTP is swept on its own straight
joint path, a LIN or CIRC along its samples.
"""

from __future__ import annotations

import numpy as np

from ..findings import Finding
from ..motion import PtpTrajectory, Trajectory
from ..units import MM
from ..workcell.collision import CONTACT_TOLERANCE, CollisionModel

__all__ = ["cell_findings"]

_PTP_SAMPLES = 65
"""Joint-path samples of a PTP where the depth of a collision is measured (the sweep itself
needs only its two ends: its path is the chord)."""
_DEPTH_SAMPLES = 400
"""At most this many configurations are evaluated to measure how deep a collision goes."""


def cell_findings(model: CollisionModel, motion, margin: float) -> list[Finding]:
    """The 'collision' error and 'clearance' warning of `motion` (a PTP or a sampled
    trajectory; anything else has none) against the cell of `model`, `margin` [m] being the
    cell's clearance margin. At most one of each: the first in time."""
    path = _joint_path(motion)
    if path is None:
        return []
    Q, timer = path
    ok, s = model.sweep(Q, margin)
    if ok:
        return []
    c = model.distances(_at(Q, s))
    if c.distance > CONTACT_TOLERANCE and c.cell_pair is not None:
        # within the margin, not touching: a contact further on is the error (and says more)
        i = int(s)
        rest = np.vstack([_at(Q, s), Q[i + 1 :]]) if i + 1 < len(Q) else _at(Q, s)[None]
        ok, r = model.sweep(rest, 0.0)
        if ok:
            closest, pair, at = _closest(model, Q, s)
            return [
                Finding(
                    "clearance",
                    "warning",
                    f"{pair[0]} comes within {closest / MM:.1f} mm of {pair[1]} (margin "
                    f"{margin / MM:g} mm) at t = {timer(at):.3f} s into the motion",
                    time=timer(at),
                    data={"pair": list(pair), "distance": closest},
                )
            ]
        s = s + r * (i + 1 - s) if r < 1 else i + r  # rest[0] is at s, rest[k] is Q[i + k]
        c = model.distances(_at(Q, s))
    pair = c.pair or ("?", "?")
    depth = _depth(model, Q, s, pair)
    return [
        Finding(
            "collision",
            "error",
            f"{pair[0]} touches {pair[1]} at t = {timer(s):.3f} s into the motion "
            f"(penetration up to {depth / MM:.1f} mm)",
            time=timer(s),
            data={"pair": list(pair), "depth": depth},
        )
    ]


def _joint_path(motion):
    """(Q, timer): the joint path to sweep and the time [s] into the motion of a fractional
    row of it, or None for a motion without one (a dwell, a PTP that stays)."""
    if isinstance(motion, PtpTrajectory):
        if motion.steps == 0:
            return None
        return np.array([motion.q_start, motion.q_target]), motion.profile.time_at
    if isinstance(motion, Trajectory) and len(motion.t) >= 2:
        t = np.asarray(motion.t)
        return np.asarray(motion.q), lambda s: float(np.interp(s, np.arange(len(t)), t))
    return None


def _at(Q: np.ndarray, s: float) -> np.ndarray:
    i = min(int(s), len(Q) - 1)
    if i + 1 >= len(Q):
        return Q[-1]
    return Q[i] + (s - i) * (Q[i + 1] - Q[i])


def _rows_after(Q: np.ndarray, s: float) -> list[tuple[float, np.ndarray]]:
    """(fractional row, configuration) from `s` to the end of the path: a PTP's chord
    sampled, a trajectory's own samples (at most :data:`_DEPTH_SAMPLES` of them)."""
    if len(Q) == 2:  # a PTP's chord: sample it
        return [(x, Q[0] + x * (Q[1] - Q[0])) for x in np.linspace(s, 1.0, _PTP_SAMPLES)]
    first = min(int(np.ceil(s)), len(Q) - 1)
    idx = np.arange(first, len(Q))
    if len(idx) > _DEPTH_SAMPLES:
        idx = idx[np.linspace(0, len(idx) - 1, _DEPTH_SAMPLES).astype(int)]
    return [(s, _at(Q, s))] + [(float(k), Q[k]) for k in idx]


def _closest(model: CollisionModel, Q: np.ndarray, s: float):
    """(distance [m], pair, fractional row) of the closest approach to a cell object from
    `s` on (the samples of :func:`_rows_after`)."""
    best = (np.inf, ("?", "?"), s)
    for x, q in _rows_after(Q, s):
        c = model.distances(q)
        if c.cell_pair is not None and c.cell_distance < best[0]:
            best = (c.cell_distance, c.cell_pair, x)
    return best


def _depth(model: CollisionModel, Q: np.ndarray, s: float, pair) -> float:
    """[m] How deep `pair` goes into each other after `s`, until it separates again (at
    most :data:`_DEPTH_SAMPLES` configurations evaluated)."""
    deepest = 0.0
    key = tuple(pair)
    for _, q in _rows_after(Q, s):
        d = model.distances(q).per_pair.get(key, np.inf)
        if d > CONTACT_TOLERANCE and deepest > 0:
            break  # out again
        deepest = max(deepest, -d)
    return deepest
