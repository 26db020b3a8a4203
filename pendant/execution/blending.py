"""Fly-by in a program: which motions blend into the next (their ``zone=``), which stop
exactly and why, and the planned motions re-cut around their blends
(:mod:`pendant.motion.blend` does the mathematics).

**Rules** (each a warning at the zone's line and column):

- 'blend-dropped': a zone before a WAIT, at the end of the program, on or before a motion
  in contact (UNTIL CONTACT, COMPLIANT: they start and end at rest), or in a plan made
  without zones (Step mode: every target an exact stop) is an exact stop.
- 'zone-reduced': a zone larger than half of either adjoining motion (its TCP path length;
  a PTP's straight distance from its start's TCP to its target's) is reduced to that half;
  a blend that would break a limit in its samples (a joint's velocity or acceleration, a
  joint limit, the T1 speed, the arm's configuration) is reduced to an exact stop, and the
  message says why.

**Segments.** A blend belongs to the motion whose target it flies by: segment i plays its
motion up to where motion i+1 starts (t_s), then the blend, and ends where the blend ends,
on motion i+1's path; segment i+1 starts there (its first T_o of motion is inside segment
i). So while the robot rounds a corner the operator sees the line of the target being
flown by, and the next line starts once the arm is on that line's own path. Every sample
time is a whole control period and strictly increasing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..findings import Finding
from ..language.syntax import Motion, Wait
from ..motion import MotionOptions, MotionSummary, PtpTrajectory, Trajectory
from ..motion.blend import (
    Blend,
    blend,
    path_length,
    ptp_ramp,
    ramp_factor,
    retimed_ptp,
    retimed_steps,
    usable_zone,
)

__all__ = ["Fly", "fly_by_plan", "blend_motions", "BlendRecord"]


def _zone(st) -> float | None:
    return st.zone if isinstance(st, Motion) else None


def _zone_col(st) -> int:
    col = getattr(st, "zone_col", None)
    return st.col if col is None else col


def _in_contact(st) -> bool:
    return isinstance(st, Motion) and st.contact is not None


@dataclass(frozen=True)
class Fly:
    """Which of a program's executable statements (in order) blend into the next."""

    ends: tuple[bool, ...]
    """Per statement: its zone is to be flown by into the next statement."""
    findings: tuple[Finding, ...]
    """The 'blend-dropped' warnings."""

    def blended(self, i: int) -> bool:
        """Statement `i` blends at its start or its end."""
        return self.ends[i] or (i > 0 and self.ends[i - 1])


def fly_by_plan(statements: Sequence, *, zones: bool = True) -> Fly:
    """Which statements blend into the next, from the program's text alone, and a
    'blend-dropped' warning for every zone that cannot be flown by (the module's rules)."""
    ends, findings = [], []
    for i, st in enumerate(statements):
        zone = _zone(st)
        nxt = statements[i + 1] if i + 1 < len(statements) else None
        why = None
        if zone is None:
            ends.append(False)
            continue
        if not zones:
            why = "the plan is made without zones (Step mode stops at every target)"
        elif _in_contact(st):
            why = f"a LIN ... {st.contact.kind} moves in contact and ends at rest"
        elif nxt is None:
            why = "the program ends here"
        elif isinstance(nxt, Wait):
            why = f"the WAIT on line {nxt.line} waits at rest"
        elif _in_contact(nxt):
            why = f"the LIN ... {nxt.contact.kind} on line {nxt.line} starts at rest"
        if why is None:
            ends.append(True)
            continue
        ends.append(False)
        findings.append(
            Finding(
                "blend-dropped",
                "warning",
                f"{st.kind} zone={zone * 1e3:g} mm: an exact stop at its target, since {why}",
                line=st.line,
                col=_zone_col(st),
                data={"zone": zone, "reason": why},
            )
        )
    return Fly(tuple(ends), tuple(findings))


@dataclass(frozen=True)
class BlendRecord:
    """One blend made: at the target of the motion on `line`."""

    line: int
    zone: float
    """Zone used [m] (after any reduction)."""
    overlap: float
    """T_o [s]: the time the blend saves against an exact stop."""
    deviation: float
    """Largest distance of the TCP from the target over the blend [m]."""
    space: str
    """'cartesian' or 'joint'."""
    peak_tcp_acceleration: float
    """[m/s^2]"""


def _steps(motion, ramps) -> int | None:
    """Control periods of a motion that can blend (a PTP re-timed by `ramps`), or None."""
    if isinstance(motion, PtpTrajectory):
        if motion.steps < 2 or motion.profile.distance == 0:
            return None
        return retimed_steps(motion, *ramps)
    if isinstance(motion, Trajectory) and len(motion) >= 3:
        return len(motion) - 1
    return None


def _samples(motion, ramps, window: slice | None = None) -> Trajectory:
    """The motion's samples (those of `window`: then a PTP's TCP positions only, what a
    joint-space blend reads of them), a PTP re-timed by `ramps`."""
    if isinstance(motion, PtpTrajectory):
        return retimed_ptp(motion, *ramps, window=window, positions_only=window is not None)
    if window is None:
        return motion
    k = np.arange(len(motion))[window]
    return _slice(motion, int(k[0]), int(k[-1]))


def _length(motion) -> float:
    """The motion's length for the half-length rule [m]: its TCP path's, a PTP's TCP
    distance from its start to its target."""
    if isinstance(motion, PtpTrajectory):
        p0, p1 = motion.robot.fk_positions(np.array([motion.q_start, motion.q_target]))
        return float(np.linalg.norm(p1 - p0))
    return path_length(motion)


_WINDOW = 48
"""Samples at each end of a PTP computed first for its blend (without samples kept); more
when the zone reaches beyond them."""


def blend_motions(
    robot,
    statements: Sequence,
    motions: list,
    fly: Fly,
    options: MotionOptions,
    *,
    samples: bool = True,
) -> tuple[list, list[Finding], list[BlendRecord]]:
    """The `motions` of the executable `statements` (planned to exact stops, attributed to
    their lines) re-cut around the blends `fly` asks for: every motion that blends is
    returned as a :class:`~pendant.motion.Trajectory` (its samples from where the blend
    before it ends, up to its own blend's end; a PTP re-timed where its ramp at a blend is
    made gentler), or without `samples` as a :class:`~pendant.motion.MotionSummary` (a PTP
    then sampled only near its blends); the others unchanged. Also returns the
    'zone-reduced' warnings (each added to its motion's findings too) and the blends made."""
    n = len(statements)
    ok = [fly.blended(i) and m.ok for i, m in enumerate(motions)]
    ramps = _ramps(robot, motions, fly, ok)
    steps = [_steps(m, ramps[i]) if ok[i] else None for i, m in enumerate(motions)]
    full: dict[int, Trajectory] = {}

    def whole(i):
        if i not in full:
            full[i] = _samples(motions[i], ramps[i])
        return full[i]

    blends: list[Blend | None] = [None] * n
    notes: list[list[Finding]] = [[] for _ in range(n)]
    records: list[BlendRecord] = []
    findings: list[Finding] = []
    for i in range(n - 1):
        if not fly.ends[i] or steps[i] is None or steps[i + 1] is None:
            continue
        st, nxt = statements[i], statements[i + 1]
        ma, mb = motions[i], motions[i + 1]
        zone = float(st.zone)
        len_a, len_b = _length(ma), _length(mb)
        used = usable_zone(zone, len_a, len_b)
        if used < zone:
            this = len_a <= len_b
            what = (
                f"this {st.kind} ({len_a * 1e3:.1f} mm long)"
                if this
                else f"the {nxt.kind} on line {nxt.line} ({len_b * 1e3:.1f} mm long)"
            )
            notes[i].append(
                Finding(
                    "zone-reduced",
                    "warning",
                    f"{st.kind} zone={zone * 1e3:g} mm reduced to {used * 1e3:.1f} mm: half of "
                    f"{what}",
                    line=st.line,
                    col=_zone_col(st),
                    data={"zone": zone, "reduced_to": used},
                )
            )
        cartesian = st.kind != "PTP" and nxt.kind != "PTP"
        na, nb = steps[i], steps[i + 1]
        w = _WINDOW
        while True:
            lazy = not samples and (isinstance(ma, PtpTrajectory) or isinstance(mb, PtpTrajectory))
            if lazy and w < max(na, nb) // 2:
                wa, wb = min(w, na), min(w, nb)
                a = whole(i) if i in full else _samples(ma, ramps[i], slice(na - wa, None))
                b = whole(i + 1) if i + 1 in full else _samples(mb, ramps[i + 1], slice(0, wb + 1))
                room = (min(na // 2, wa - 1), min(nb // 2, wb - 1))
            else:
                a, b, room, w = whole(i), whole(i + 1), (na // 2, nb // 2), max(na, nb)
            made = blend(robot, a, b, used, cartesian=cartesian, options=options, room=room)
            if made.steps < min(room) or room == (na // 2, nb // 2):
                break
            w *= 4  # the overlap reached the window's end: the zone may reach further
        if made.steps == 0:
            why = made.reason or ("the zone is smaller than the TCP's travel in one control period")
            notes[i].append(
                Finding(
                    "zone-reduced",
                    "warning",
                    f"{st.kind} zone={zone * 1e3:g} mm reduced to an exact stop: {why}",
                    line=st.line,
                    col=_zone_col(st),
                    data={"zone": zone, "reduced_to": 0.0, "reason": why},
                )
            )
            continue
        blends[i] = made
        records.append(
            BlendRecord(
                st.line,
                used,
                made.duration,
                made.deviation,
                made.space,
                made.peak_tcp_acceleration,
            )
        )
    out = list(motions)
    for i in range(n):
        findings += notes[i]
        before = blends[i - 1] if i > 0 else None
        own = blends[i]
        if before is None and own is None:
            if notes[i]:
                out[i] = out[i].with_findings(notes[i])
            continue
        if samples:
            out[i] = _cut(whole(i), before, own, statements[i], notes[i])
        else:
            out[i] = _summary(
                motions[i], steps[i], options.dt, before, own, statements[i], notes[i]
            )
    return out, findings, records


def _ramps(robot, motions: list, fly: Fly, ok: list[bool]) -> list[tuple[float, float]]:
    """(k_start, k_end) per motion: each PTP at a blend with its ramp there made gentle
    enough for the two motions' accelerations to add up within the joints' limits
    (:func:`ramp_factor`); (1, 1) elsewhere (a PTP keeps its programmed ramps where it does
    not blend)."""
    n = len(motions)
    ramps = [[1.0, 1.0] for _ in range(n)]
    for i in range(n - 1):
        a, b = motions[i], motions[i + 1]
        if not fly.ends[i] or not ok[i] or not ok[i + 1]:
            continue
        pa = a if isinstance(a, PtpTrajectory) and a.profile.distance > 0 else None
        pb = b if isinstance(b, PtpTrajectory) and b.profile.distance > 0 else None
        if pa is None and pb is None:
            continue
        if (pa is None and not isinstance(a, Trajectory)) or (
            pb is None and not isinstance(b, Trajectory)
        ):
            continue
        k = ramp_factor(
            robot,
            ptp_ramp(pa) if pa is not None else None,
            ptp_ramp(pb) if pb is not None else None,
            qdd_before=None if pa is not None else a.qdd[(len(a) - 1) // 2 :],
            qdd_after=None if pb is not None else b.qdd[: (len(b) - 1) // 2 + 1],
        )
        if k is None:  # the path leaves no room: the blend's check says so
            continue
        if pa is not None:
            ramps[i][1] = k
        if pb is not None:
            ramps[i + 1][0] = k
    return [tuple(r) for r in ramps]


def _slice(traj: Trajectory, k0: int, k1: int) -> Trajectory:
    """Samples k0..k1 of `traj`, times from 0, findings shifted (none before 0)."""
    t0 = float(traj.t[k0])
    return traj.replaced(
        t=traj.t[k0 : k1 + 1] - t0,
        q=traj.q[k0 : k1 + 1],
        qd=traj.qd[k0 : k1 + 1],
        qdd=traj.qdd[k0 : k1 + 1],
        tcp=traj.tcp[k0 : k1 + 1],
        sigma_min=traj.sigma_stored[k0 : k1 + 1],  # not computed here
        line=traj.line[k0 : k1 + 1],
        # a finding of the part flown through in the blend before stays, at the start
        findings=tuple(_shifted(f, t0) for f in traj.findings),
        segment_starts=(0,),
    )


def _shifted(f: Finding, t0: float) -> Finding:
    if f.time is None:
        return f
    return replace(f.at(time_offset=-t0), time=max(0.0, f.time - t0))


def _summary(motion, steps, dt, before, own, st, notes) -> MotionSummary:
    """What :func:`_cut` would keep of a motion (duration, end, findings), computed as it
    would be, to the last bit: sample k at k * dt."""
    k0 = before.steps if before is not None else 0
    k1 = steps - (own.steps if own is not None else 0)
    t0 = k0 * dt
    body = k1 * dt - t0
    found = [_shifted(f, t0) for f in motion.findings]
    if own is not None:
        found += [f.at(line=st.line, col=st.col, time_offset=body) for f in own.findings]
        q_end = own.samples.q[-1].copy()
        duration = float(own.samples.t[-1] + body)
    else:
        q_end = np.array(motion.q_end, dtype=float)
        duration = body
    return MotionSummary(duration, q_end, tuple(found) + tuple(notes), motion.kinds)


def _cut(
    traj: Trajectory, before: Blend | None, own: Blend | None, st, notes: list[Finding]
) -> Trajectory:
    """`traj` from where the blend `before` ends to where its `own` blend starts, followed
    by that blend's samples, times from 0, every sample attributed to the statement's line."""
    k0 = before.steps if before is not None else 0
    k1 = len(traj) - 1 - (own.steps if own is not None else 0)
    body = _slice(traj, k0, k1)
    if own is None:
        return body.with_findings(notes)
    tail = own.samples.with_line(st.line)
    tail = tail.replaced(findings=tuple(f.at(line=st.line, col=st.col) for f in own.findings))
    joined = Trajectory.concatenate([body, tail])
    return joined.replaced(segment_starts=(0,), kinds=traj.kinds).with_findings(notes)
