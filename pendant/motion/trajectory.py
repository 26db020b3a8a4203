"""The trajectory value: what every motion command produces and every consumer reads."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..findings import Finding
from ..units import T1_SPEED_LIMIT
from .checks import sigma_min_of

__all__ = [
    "Trajectory",
    "SigmaOnRead",
    "MotionSummary",
    "MotionOptions",
    "DEFAULT_DT",
    "MAX_MOTION_SAMPLES",
    "sample_spacing",
]

DEFAULT_DT = 0.004
"""Control (interpolation) period [s], as on most industrial controllers."""

MAX_MOTION_SAMPLES = 32_768
"""Most samples of one motion: 131 s at the 4 ms control period (the example programs' longest
motion lasts 20 s). A longer motion is sampled every duration / 32 767 instead (a 2 m LIN at
0.1 mm/s: every 0.61 s, 61 um of path), so that its memory (75 MB while it is solved) and
planning time do not grow with its duration; every check still applies to every sample."""


@dataclass(frozen=True)
class MotionOptions:
    """Planning options shared by PTP, LIN and CIRC."""

    dt: float = DEFAULT_DT
    """Control period: one sample every dt [s]."""
    path_tolerance: float = 1e-4
    """Largest allowed deviation of the TCP from the programmed LIN/CIRC path between two
    samples, when the controller interpolates joints linearly between them [m]."""
    singularity_threshold: float = 0.02
    """sigma_min below which a sample counts as near a singularity."""
    jump_threshold: float = 0.2
    """A joint moving more than this between two samples (and more than 10 times what its
    velocity limit allows) is a change of IK branch [rad or m]."""
    reduced_speed: bool = False
    """Manual reduced-speed mode (T1): the TCP must stay under `reduced_speed_limit`."""
    reduced_speed_limit: float = T1_SPEED_LIMIT
    """TCP speed limit in T1 [m/s] (ISO 10218-1: 250 mm/s)."""
    orientation_speed: float = np.pi
    """Largest TCP angular speed of LIN/CIRC motions [rad/s] (180 deg/s)."""
    orientation_acceleration: float = 2 * np.pi
    """Largest TCP angular acceleration of LIN/CIRC motions [rad/s^2] (360 deg/s^2)."""
    max_samples: int = MAX_MOTION_SAMPLES
    """Most samples of one motion (see :data:`MAX_MOTION_SAMPLES`)."""

    def __post_init__(self):
        if not (
            self.dt > 0
            and self.path_tolerance > 0
            and self.singularity_threshold >= 0
            and self.max_samples >= 2
        ):
            raise ValueError(f"invalid motion options {self}")


def sample_spacing(steps: int, options: MotionOptions) -> tuple[int, float]:
    """(intervals, period [s]) of a motion lasting `steps` control periods: one sample every
    control period, or `options.max_samples` - 1 intervals of steps * dt / (max_samples - 1)
    each when that is fewer (the duration is the same)."""
    most = options.max_samples - 1
    if steps <= most:
        return steps, options.dt
    return most, steps * options.dt / most


class SigmaOnRead:
    """A trajectory's sigma_min not computed yet: computed from its joint values when first
    read (:attr:`Trajectory.sigma_min`), by :func:`~.checks.sigma_min_of` of
    ``robot.sample``'s Jacobians, the numbers a planner that computed them at once has.

    What a LIN or CIRC plan stores: its checks took sigma_min where they need it (see
    :func:`~.checks.sigma_min_screened`: the same findings), the samples' own values wait for
    a reader (a preview, a plot, an export). `known` (with its boolean `mask`): values
    already there, kept (those the screening computed, the parts of a concatenation that
    had theirs)."""

    __slots__ = ("robot", "known", "mask")

    CHUNK = 4096
    """Samples whose Jacobians are held at once while computing."""

    def __init__(self, robot, known: np.ndarray | None = None, mask: np.ndarray | None = None):
        self.robot, self.known, self.mask = robot, known, mask

    def take(self, k) -> SigmaOnRead:
        """The values at sample indices (or slice) `k`, still to be computed."""
        if self.mask is None:
            return self
        return SigmaOnRead(self.robot, self.known[k], self.mask[k])

    __getitem__ = take

    def values(self, q: np.ndarray) -> np.ndarray:
        """(N,) sigma_min at the (N, n) joint values `q` of the trajectory."""
        n = len(q)
        out = np.empty(n) if self.known is None else self.known.copy()
        todo = np.arange(n) if self.mask is None else np.flatnonzero(~self.mask)
        for a in range(0, len(todo), self.CHUNK):
            idx = todo[a : a + self.CHUNK]
            Q = q[idx]
            if len(Q) == 1:  # never one configuration alone: a batch's numbers
                Q = np.vstack([Q, Q])
            out[idx] = sigma_min_of(self.robot.sample(Q)[1])[: len(idx)]
        return out

    @staticmethod
    def concatenate(robot, parts: Sequence[tuple[object, np.ndarray]]) -> SigmaOnRead:
        """The values of parts (an array, or a :class:`SigmaOnRead` of `robot`; with their
        joint values) one after the other, those still to be computed left so."""
        known, mask = [], []
        for p, q in parts:
            n = len(q)
            if isinstance(p, SigmaOnRead):
                known.append(np.zeros(n) if p.known is None else p.known)
                mask.append(np.zeros(n, dtype=bool) if p.mask is None else p.mask)
            else:
                known.append(np.asarray(p, dtype=float))
                mask.append(np.ones(n, dtype=bool))
        return SigmaOnRead(robot, np.concatenate(known), np.concatenate(mask))


class _SigmaField:
    """The descriptor of :attr:`Trajectory.sigma_min`: an array, or a :class:`SigmaOnRead`
    computed (once) when read."""

    def __set_name__(self, owner, name):
        self.slot = "_" + name

    def __get__(self, obj, owner=None):
        if obj is None:  # no default value for the dataclass field
            raise AttributeError(self.slot[1:])
        v = obj.__dict__[self.slot]
        if isinstance(v, SigmaOnRead):
            v = v.values(obj.q)
            obj.__dict__[self.slot] = v
        return v

    def __set__(self, obj, value):
        if not isinstance(value, SigmaOnRead):
            value = np.asarray(value)
        obj.__dict__[self.slot] = value


def _joined_sigma(parts):
    """sigma_min of parts (values as stored, joint values) one after the other: still to be
    computed where it was, when that is for one robot; else computed now."""
    robots = {id(v.robot): v.robot for v, _ in parts if isinstance(v, SigmaOnRead)}
    if len(robots) == 1:
        return SigmaOnRead.concatenate(next(iter(robots.values())), parts)
    return np.concatenate([v.values(q) if isinstance(v, SigmaOnRead) else v for v, q in parts])


class WithFindings:
    """What a motion found, read the same way for every kind of motion: its error findings
    and whether there are none. Mixed into the dataclasses that have a ``findings`` field."""

    findings: tuple[Finding, ...]

    @property
    def errors(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "error")

    @property
    def ok(self) -> bool:
        """True when no finding is an error."""
        return not self.errors


@dataclass(frozen=True, eq=False)
class Trajectory(WithFindings):
    """A time-parameterised joint trajectory, one sample per control period (fewer, evenly
    spread, over a motion longer than :data:`MAX_MOTION_SAMPLES` periods; a dwell's two ends).

    N samples of an n-axis robot. Positions and velocities are exact at the samples (PTP: the
    profile; LIN/CIRC: IK and ``J^+`` of the path twist, eq. 3.12); accelerations are finite
    differences of the velocities.
    """

    t: np.ndarray
    """(N,) sample times from the start [s]."""
    q: np.ndarray
    """(N, n) joint positions [rad or m]."""
    qd: np.ndarray
    """(N, n) joint velocities [rad/s or m/s]."""
    qdd: np.ndarray
    """(N, n) joint accelerations [rad/s^2 or m/s^2]."""
    tcp: np.ndarray
    """(N, 4, 4) TCP poses T_base_tcp [m]."""
    sigma_min: np.ndarray = _SigmaField()
    """(N,) smallest singular value of the task Jacobian at each sample. A LIN or CIRC
    stores it as a :class:`SigmaOnRead`, computed when first read."""
    line: np.ndarray
    """(N,) program line each sample comes from (0 when not from a program)."""
    findings: tuple[Finding, ...] = ()
    max_deviation: float = 0.0
    """Largest TCP deviation from the programmed path between samples [m] (0 for PTP): exact
    where it could approach the tolerance, a proven upper bound elsewhere."""
    segment_starts: tuple[int, ...] = (0,)
    """Index of the first sample of each motion segment."""
    kinds: tuple[str, ...] = field(default=())
    """Motion type of each segment ('PTP', 'LIN', 'CIRC', 'WAIT')."""

    def __len__(self) -> int:
        return len(self.t)

    @property
    def sigma_stored(self) -> np.ndarray | SigmaOnRead:
        """:attr:`sigma_min` as stored, not computed by reading it: an array or a
        :class:`SigmaOnRead` (either sliced with ``[k]``), for ``dataclasses.replace`` to be
        given (which reads every field it is not given)."""
        return self.__dict__["_sigma_min"]

    def replaced(self, **changes) -> Trajectory:
        """``dataclasses.replace`` with `changes`, sigma_min kept as stored unless changed:
        ``replace`` reads every field it is not given, which would compute it."""
        changes.setdefault("sigma_min", self.sigma_stored)
        return replace(self, **changes)

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1]) if len(self.t) else 0.0

    @property
    def sample_count(self) -> int:
        """Number of samples (:meth:`sampled` returns this many at most)."""
        return len(self.t)

    @property
    def q_end(self) -> np.ndarray:
        """(n,) joint values at the end [rad or m] (a read-only view)."""
        q = self.q[-1]
        q.flags.writeable = False
        return q

    def sampled(self, max_samples: int | None = None) -> Trajectory:
        """The trajectory itself, or at most `max_samples` (>= 2) of its samples, evenly
        spread, the first and the last always among them."""
        n = len(self.t)
        if max_samples is None or n <= max_samples:
            return self
        k = np.unique(np.linspace(0, n - 1, max(2, max_samples)).round().astype(int))
        return self._take(k)

    def summary(self) -> MotionSummary:
        """What remains of it once checked: duration, end configuration, findings."""
        q_end = self.q[-1].copy() if len(self.t) else np.full(self.q.shape[1], np.nan)
        return MotionSummary(self.duration, q_end, self.findings, self.kinds)

    def _take(self, k: np.ndarray) -> Trajectory:
        """The samples at indices `k` (sorted, first and last included)."""
        starts = np.searchsorted(k, np.asarray(self.segment_starts))
        return self.replaced(
            t=self.t[k],
            q=self.q[k],
            qd=self.qd[k],
            qdd=self.qdd[k],
            tcp=self.tcp[k],
            sigma_min=self.sigma_stored[k],
            line=self.line[k],
            segment_starts=tuple(int(i) for i in starts),
        )

    @property
    def tcp_position(self) -> np.ndarray:
        """(N, 3) TCP positions [m]."""
        return self.tcp[:, :3, 3]

    @property
    def tcp_speed(self) -> np.ndarray:
        """(N,) TCP speed [m/s], by finite differences of the positions."""
        if len(self.t) < 2:
            return np.zeros(len(self.t))
        return np.linalg.norm(np.gradient(self.tcp_position, self.t, axis=0), axis=1)

    def with_line(self, line: int) -> Trajectory:
        """The trajectory with every sample and finding attributed to program `line`."""
        return self.replaced(
            line=np.full(len(self.t), line, dtype=int),
            findings=tuple(f.at(line=line) for f in self.findings),
        )

    def with_findings(self, findings: Iterable[Finding]) -> Trajectory:
        """The trajectory with `findings` added after its own."""
        return self.replaced(findings=self.findings + tuple(findings))

    def at(self, t: float) -> np.ndarray:
        """(n,) joint values at time `t` [s], interpolated linearly between samples (as a
        controller does between control periods), clamped to the first and last sample."""
        n = len(self.t)
        if n < 2:
            return self.q[0].copy()
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        k = min(max(k, 0), n - 2)
        t0, t1 = self.t[k], self.t[k + 1]
        w = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        w = min(max(w, 0.0), 1.0)
        qa, qb = self.q[k], self.q[k + 1]
        if w == 0.0 or self.kinds == ("WAIT",):  # at a sample, or a dwell: exactly
            return qa.copy()
        return (1 - w) * qa + w * qb

    def until(self, t_end: float) -> Trajectory:
        """The samples up to time `t_end` [s] (at least two when there are), with the
        findings and segments that start by then."""
        k = int(np.searchsorted(self.t, t_end + 1e-9, side="right"))
        k = max(min(2, len(self)), min(k, len(self)))
        return self.replaced(
            t=self.t[:k],
            q=self.q[:k],
            qd=self.qd[:k],
            qdd=self.qdd[:k],
            tcp=self.tcp[:k],
            sigma_min=self.sigma_stored[:k],
            line=self.line[:k],
            findings=tuple(f for f in self.findings if (f.time or 0.0) <= t_end),
            segment_starts=tuple(s for s in self.segment_starts if s < k),
        )

    @staticmethod
    def concatenate(parts: Sequence[Trajectory]) -> Trajectory:
        """Segments one after the other. Each segment's first sample is the previous one's
        last (same configuration, at rest), so it is dropped and times continue."""
        parts = [p for p in parts if len(p)]
        if not parts:
            raise ValueError("nothing to concatenate")
        ts, qs, qds, qdds, tcps, sig, lines, finds, starts, kinds = ([] for _ in range(10))
        offset, count = 0.0, 0
        for i, p in enumerate(parts):
            sl = slice(1, None) if i > 0 else slice(None)
            starts += [count + s - (1 if i > 0 else 0) for s in p.segment_starts]
            kinds += list(p.kinds)
            ts.append(p.t[sl] + offset)
            for acc, arr in (
                (qs, p.q),
                (qds, p.qd),
                (qdds, p.qdd),
                (tcps, p.tcp),
                (lines, p.line),
            ):
                acc.append(arr[sl])
            sig.append((p.sigma_stored[sl], p.q[sl]))
            finds += [f.at(time_offset=offset) for f in p.findings]
            count += len(p.t[sl])
            offset += p.duration
        return Trajectory(
            t=np.concatenate(ts),
            q=np.concatenate(qs),
            qd=np.concatenate(qds),
            qdd=np.concatenate(qdds),
            tcp=np.concatenate(tcps),
            sigma_min=_joined_sigma(sig),
            line=np.concatenate(lines),
            findings=tuple(finds),
            max_deviation=max(p.max_deviation for p in parts),
            segment_starts=tuple(starts),
            kinds=tuple(kinds),
        )


@dataclass(frozen=True, eq=False)
class MotionSummary(WithFindings):
    """A motion once checked, without its samples: what ``pendant check`` keeps of each
    statement (its duration, where it ends and what was found), so that its memory does not
    grow with the motion. It cannot be played."""

    duration: float
    """[s]"""
    q_end: np.ndarray
    """(n,) joint values at the end [rad or m] (NaN for a motion without samples)."""
    findings: tuple[Finding, ...] = ()
    kinds: tuple[str, ...] = ()
    """Motion type ('PTP', 'LIN', 'CIRC', 'WAIT')."""

    sample_count = 0
    """A summary has no samples."""

    def summary(self) -> MotionSummary:
        return self

    def with_findings(self, findings: Iterable[Finding]) -> MotionSummary:
        """The summary with `findings` added after its own."""
        return replace(self, findings=self.findings + tuple(findings))
