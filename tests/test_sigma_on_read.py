"""A LIN or CIRC trajectory's sigma_min computed when first read (issue #15): its checks take
sigma_min from :func:`sigma_min_screened` (exact wherever a finding can depend on it), the
samples' own values wait for a reader. Against planning with the exact value at every
sample, on random LINs and CIRCs of every shipped robot, whole and in chunks, with the
threshold where stretches are found: the same findings, samples and deviation, bit for bit,
and the same sigma_min array once read. Slicing, attributing and joining a trajectory do not
compute it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pendant import Robot
from pendant.motion import (
    MotionOptions,
    Trajectory,
    cartesian,
    circ_motion,
    lin_motion,
    plan_lin,
    plan_ptp,
)
from pendant.motion.checks import sigma_min_of
from pendant.motion.trajectory import SigmaOnRead

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.toml"))
ARRAYS = ("t", "q", "qd", "qdd", "tcp", "line")


def _motions(robot: Robot, rng, count: int):
    """`count` random LINs and CIRCs (as functions of the options) from random configurations
    within the limits to the poses of configurations nearby."""
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -np.pi)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, np.pi)
    out = []
    for i in range(count):
        q0 = rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))
        q1 = np.clip(q0 + rng.normal(0.0, 0.25, robot.dof), lo, hi)
        T1 = robot.fk(q1)
        speed = float(rng.uniform(0.1, 0.6))
        if i % 2 == 0:
            out.append(
                lambda opt, q0=q0, T1=T1, v=speed: lin_motion(
                    robot, q0, T1, speed=v, acceleration=2.0, options=opt
                )
            )
            continue
        Ta = robot.fk(0.5 * (q0 + q1) + rng.normal(0.0, 0.05, robot.dof))
        out.append(
            lambda opt, q0=q0, Ta=Ta, T1=T1, v=speed: circ_motion(
                robot, q0, Ta, T1, speed=v, acceleration=2.0, options=opt
            )
        )
    return out


def _exact_plan(make, opt, monkeypatch):
    """The trajectory planned with the exact sigma_min at every sample (what the checks
    took before), and those values in sample order."""
    seen = []

    def exact(J, threshold):
        s = sigma_min_of(J)
        seen.append(s)
        return s, np.ones(len(s), dtype=bool)

    with monkeypatch.context() as m:
        m.setattr(cartesian, "sigma_min_screened_with_mask", exact)
        traj = make(opt).trajectory()
    return traj, (np.concatenate(seen) if seen else np.zeros(0))


@pytest.mark.parametrize("name", SHIPPED)
def test_sigma_on_read_changes_no_finding_and_no_value(name, monkeypatch):
    robot = Robot.load(name)
    rng = np.random.default_rng(1500 + len(name))
    stretches = reads = compared = chunked = 0
    for k, make in enumerate(_motions(robot, rng, 12)):
        chunk = 97 if k % 3 == 2 else 10**9
        monkeypatch.setattr(cartesian, "SOLVE_CHUNK", chunk)
        base, _ = _exact_plan(make, MotionOptions(), monkeypatch)
        if len(base) < 3:
            continue
        chunked += len(base) > chunk
        thresholds = {0.02, *np.quantile(base.sigma_min, [0.2, 0.6]).tolist()}
        for level in sorted(thresholds):
            opt = MotionOptions(singularity_threshold=float(level))
            exact, values = _exact_plan(make, opt, monkeypatch)
            calls = []
            real = SigmaOnRead.values

            def counted(self, q, calls=calls, real=real):
                calls.append(len(q))
                return real(self, q)

            with monkeypatch.context() as m:
                m.setattr(SigmaOnRead, "values", counted)
                traj = make(opt).trajectory()
                assert calls == [], "planning must not compute the samples' sigma_min"
                for field in ARRAYS:
                    np.testing.assert_array_equal(getattr(traj, field), getattr(exact, field))
                assert traj.findings == exact.findings
                assert traj.max_deviation == exact.max_deviation
                # read: the values the exact plan computed from the IK's Jacobians
                np.testing.assert_array_equal(traj.sigma_min, values)
                np.testing.assert_array_equal(traj.sigma_min, values)  # computed once
                reads += len(calls)
            assert calls == [len(traj)]
            stretches += sum(f.code == "singularity" for f in traj.findings)
            compared += 1
    assert compared >= 12
    assert chunked > 0, "some motions must be solved in chunks"
    assert stretches > 0, "the thresholds must give stretches near singularities"
    assert reads == compared


@pytest.fixture(scope="module")
def two_lins(ur5):
    opt = MotionOptions(dt=0.004)
    q0 = ur5.ik(
        np.array([[1, 0, 0, 0.45], [0, -1, 0, -0.4], [0, 0, -1, 0.3], [0, 0, 0, 1.0]]),
        np.radians([-60, -90, 90, -90, -90, 0]),
    )
    T1 = ur5.fk(q0).copy()
    T1[:3, 3] += [0.0, 0.3, 0.05]
    a = plan_lin(ur5, q0, T1, speed=0.5, acceleration=3.0, options=opt)
    T2 = T1.copy()
    T2[:3, 3] += [0.1, 0.0, -0.05]
    b = plan_lin(ur5, a.q_end, T2, speed=0.5, acceleration=3.0, options=opt)
    return a, b


def _unread(traj: Trajectory) -> bool:
    return isinstance(traj.sigma_stored, SigmaOnRead)


def _exact(robot, q):
    return sigma_min_of(robot.sample(np.vstack([q, q[-1:]]))[1])[: len(q)]


def test_slicing_attributing_and_joining_do_not_compute_it(ur5, two_lins):
    a, b = (Trajectory.concatenate([p]) for p in two_lins)  # fresh, unread copies
    derived = [
        a.with_line(7),
        a.with_findings(()),
        a.sampled(11),
        a.until(0.1),
        Trajectory.concatenate([a, b]),
        Trajectory.concatenate([a, b]).sampled(5).with_line(3),
    ]
    assert all(_unread(t) for t in [a, b, *derived])
    for t in derived:
        np.testing.assert_array_equal(t.sigma_min, _exact(ur5, t.q))
    assert _unread(a) and _unread(b)  # each derived trajectory computed its own
    np.testing.assert_array_equal(a.sigma_min, two_lins[0].sigma_min)
    assert not _unread(a)


def test_joined_with_values_already_there_keeps_them(ur5, two_lins):
    a, b = (Trajectory.concatenate([p]) for p in two_lins)
    ptp = plan_ptp(ur5, b.q_end, ur5.home, options=MotionOptions(dt=0.004))
    # a value already there is kept as it is, not computed again
    marked = Trajectory.concatenate([ptp])
    marked = Trajectory(**{**_fields(marked), "sigma_min": np.full(len(marked), -1.0)})
    joined = Trajectory.concatenate([a, b, marked, a.sampled(9)])
    assert _unread(joined)
    s = joined.sigma_min
    n = len(a) + len(b) - 1
    np.testing.assert_array_equal(s[:n], _exact(ur5, joined.q[:n]))
    assert (s[n : n + len(marked) - 1] == -1.0).all()
    np.testing.assert_array_equal(s[-8:], _exact(ur5, joined.q[-8:]))


def test_joined_across_robots_is_computed_for_each(ur5):
    tool = np.eye(4)
    tool[2, 3] = 0.1
    other = ur5.with_tcp(tool=tool)  # another tool: other Jacobians
    q0 = ur5.ik(
        np.array([[1, 0, 0, 0.45], [0, -1, 0, -0.4], [0, 0, -1, 0.3], [0, 0, 0, 1.0]]),
        np.radians([-60, -90, 90, -90, -90, 0]),
    )

    def up(robot, q):
        T1 = robot.fk(q).copy()
        T1[:3, 3] += [0.0, 0.05, 0.05]
        return plan_lin(robot, q, T1, speed=0.2, acceleration=1.0)

    a = up(ur5, q0)
    c = up(other, a.q_end)
    assert _unread(a) and _unread(c)
    joined = Trajectory.concatenate([a, c])
    assert not _unread(joined)
    np.testing.assert_array_equal(joined.sigma_min[: len(a)], _exact(ur5, a.q))
    np.testing.assert_array_equal(joined.sigma_min[len(a) :], _exact(other, c.q)[1:])


def _fields(traj: Trajectory) -> dict:
    return {
        "t": traj.t,
        "q": traj.q,
        "qd": traj.qd,
        "qdd": traj.qdd,
        "tcp": traj.tcp,
        "sigma_min": traj.sigma_min,
        "line": traj.line,
        "findings": traj.findings,
        "kinds": traj.kinds,
    }


def test_a_planned_program_with_zones_leaves_its_lin_and_circ_unread(ur5):
    """The blends cut the flown-by LINs and CIRCs into pieces and join them to the blends'
    samples: still unread, and once read the values of their own joint values."""
    from pendant.execution import plan_program
    from pendant.language import parse_program

    text = (ROOT / "programs" / "demo_ur5.pnd").read_text()
    plan = plan_program(parse_program(text), Robot.load("ur5"))
    assert plan.blends, "the demo flies by its corners"
    cart = [s for s in plan.segments if s.kind in ("LIN", "CIRC")]
    assert cart and all(_unread(s.motion) for s in cart)
    for s in cart:
        robot = Robot.load("ur5").with_tcp(tool=_demo_tool())
        np.testing.assert_array_equal(s.motion.sigma_min, _exact(robot, s.motion.q))


def _demo_tool():
    from pendant.transforms import transform_from_xyz_abc

    return transform_from_xyz_abc(0.0, 0.0, 0.1, 0.0, 0.0, 0.0)


def test_a_cut_trajectory_computes_only_the_part_it_keeps(monkeypatch):
    """An UNTIL CONTACT stop cut between two samples (the planner's fallback): sigma_min of
    the samples kept and of the stop, as computed at once, without the rest of the motion's."""
    from pendant.execution import planner

    robot = Robot.load("ur5")
    q0 = robot.home + np.array([0.1, 0.2, -0.3, 0.1, 0.2, 0.0])
    T1 = robot.fk(q0 + np.array([0.3, -0.2, 0.2, 0.1, -0.1, 0.2]))
    traj = plan_lin(robot, q0, T1, speed=0.3, acceleration=2.0)
    assert isinstance(traj.sigma_stored, SigmaOnRead)
    seen = []
    real = SigmaOnRead.values
    monkeypatch.setattr(SigmaOnRead, "values", lambda self, q: seen.append(len(q)) or real(self, q))
    s = 40.4
    q_stop = traj.q[40] + 0.4 * (traj.q[41] - traj.q[40])
    cut = planner._cut(robot, traj, s, q_stop)
    assert seen == [41] and len(cut) == 42 < len(traj)
    expected = sigma_min_of(robot.sample(np.vstack([traj.q[:41], q_stop]))[1])
    np.testing.assert_allclose(cut.sigma_min, expected, rtol=1e-12, atol=1e-15)
