"""LIN and CIRC solved and checked in chunks (issue #15: memory that does not grow with a
motion's duration): the same samples and the same findings, bit for bit, as all at once, on
every shipped robot and for every finding a path check makes; the summary that keeps no
samples says what the trajectory says, in memory bounded by a chunk."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from pendant import Robot
from pendant.execution import plan_program
from pendant.language import parse_program
from pendant.motion import MotionOptions, cartesian, circ_motion, lin_motion
from pendant.transforms import transform_from_xyz_abc

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.toml"))
FIELDS = ("t", "q", "qd", "qdd", "tcp", "sigma_min", "line")


def _pose(x, y, z):
    return transform_from_xyz_abc(x, y, z, 0.0, 0.0, np.pi)


def assert_same_in_chunks(make, monkeypatch, chunks=(97, 256, 1000)):
    """The motion `make()` planned whole and in chunks of each size: equal arrays, findings,
    deviation; its summary (whole and in chunks) the trajectory's. Returns the trajectory."""
    monkeypatch.setattr(cartesian, "SOLVE_CHUNK", 10**9)
    monkeypatch.setattr(cartesian, "CHECK_CHUNK", 10**9)
    whole = make().trajectory()
    summary = whole.summary()
    assert len(whole) > max(chunks[:2]), "the motion must span several chunks"
    for chunk in chunks:
        monkeypatch.setattr(cartesian, "SOLVE_CHUNK", chunk)
        monkeypatch.setattr(cartesian, "CHECK_CHUNK", chunk)
        parts = make().trajectory()
        for name in FIELDS:
            np.testing.assert_array_equal(getattr(parts, name), getattr(whole, name), name)
        assert parts.findings == whole.findings
        assert parts.max_deviation == whole.max_deviation
        light = make().summary()
        assert light.findings == summary.findings
        assert light.duration == summary.duration
        np.testing.assert_array_equal(light.q_end, summary.q_end)
    return whole


@pytest.mark.parametrize("name", SHIPPED)
def test_every_robot_solves_a_long_lin_the_same_in_chunks(name, monkeypatch):
    robot = Robot.load(name)
    q0 = robot.home.copy()
    T1 = robot.fk(q0).copy()
    T1[:3, 3] += [0.0, 0.08, -0.03] if robot.dof >= 3 else [0.0, 0.05, 0.0]
    assert_same_in_chunks(
        lambda: lin_motion(robot, q0, T1, speed=0.05, acceleration=0.5), monkeypatch
    )


@pytest.fixture(scope="module")
def ur5_start(ur5):
    return ur5.ik(_pose(0.45, -0.5, 0.3), np.radians([-60, -90, 90, -90, -90, 0]))


def test_rate_limits_deviation_and_t1_found_the_same_in_chunks(ur5, ur5_start, monkeypatch):
    T1 = _pose(0.45, 0.5, 0.3)
    fast = MotionOptions(dt=0.0005)
    traj = assert_same_in_chunks(
        lambda: lin_motion(ur5, ur5_start, T1, speed=2.0, acceleration=50.0, options=fast),
        monkeypatch,
    )
    assert {"joint-velocity", "joint-acceleration"} <= {f.code for f in traj.findings}
    tight = MotionOptions(reduced_speed=True, path_tolerance=1e-7)
    traj = assert_same_in_chunks(
        # limited to the T1 speed (a warning), the TCP's speed checked sample by sample
        lambda: lin_motion(ur5, ur5_start, T1, speed=0.5, acceleration=1.0, options=tight),
        monkeypatch,
    )
    assert {"path-deviation", "tcp-speed"} <= {f.code for f in traj.findings}


def test_a_singular_stretch_and_a_path_cut_short_are_found_the_same_in_chunks(
    ur5, ur5_start, monkeypatch
):
    """Over the base towards the far side: a shoulder singularity spanning chunks, then the
    path leaves the workspace (the samples up to there, the same)."""
    traj = assert_same_in_chunks(
        lambda: lin_motion(ur5, ur5_start, _pose(-0.1, 0.1, 0.6), speed=0.2, acceleration=1.0),
        monkeypatch,
    )
    codes = [f.code for f in traj.findings]
    assert "singularity" in codes and "unreachable" in codes
    stretch = next(f for f in traj.findings if f.code == "singularity")
    h = traj.t[1]
    first, last = round(stretch.data["start"] / h), round(stretch.data["end"] / h)
    assert any(first < 97 * m <= last for m in range(1, len(traj) // 97 + 1))  # split


def test_a_circ_is_solved_the_same_in_chunks(ur5, ur5_start, monkeypatch):
    assert_same_in_chunks(
        lambda: circ_motion(
            ur5,
            ur5_start,
            _pose(0.6, 0.0, 0.3),
            _pose(0.45, 0.5, 0.3),
            speed=0.2,
            acceleration=1.0,
        ),
        monkeypatch,
    )


def test_exactly_singular_samples_get_the_same_finite_difference_rates(ur5, monkeypatch):
    """A path along which the wrist stays exactly singular (joint 5 at zero): the rates there
    are finite differences of the neighbours, across chunk boundaries too."""
    q0 = np.array([0.3, -1.2, 1.5, -1.9, 0.0, 0.4])
    T1 = ur5.fk(q0).copy()
    T1[:3, 3] += [0.0, 0.0, 0.1]
    traj = assert_same_in_chunks(
        lambda: lin_motion(ur5, q0, T1, speed=0.05, acceleration=0.5), monkeypatch
    )
    assert (traj.sigma_min <= 1e-9).sum() > 10


def test_checking_a_slow_motion_holds_what_a_fast_one_holds(ur5, ur5_start):
    """The summary of a LIN ten times slower (ten times the samples) peaks within 1.25x of
    the fast one's heap: it is solved and checked CHECK_CHUNK samples at a time."""
    T1 = _pose(0.45, 0.5, 0.3)

    def peak(speed):
        motion = lin_motion(ur5, ur5_start, T1, speed=speed, acceleration=20.0)
        tracemalloc.start()
        base = tracemalloc.get_traced_memory()[0]
        motion.summary()
        top = tracemalloc.get_traced_memory()[1] - base
        tracemalloc.stop()
        return motion.sample_count, top

    (n_fast, fast), (n_slow, slow) = peak(0.4), peak(0.04)
    assert n_fast > cartesian.CHECK_CHUNK and n_slow > 9 * n_fast
    assert slow <= 1.25 * fast, (fast, slow)


def test_a_slow_program_checked_without_samples_finds_what_its_plan_finds(ur5):
    text = (ROOT / "programs/weld_ur5.pnd").read_text()
    program = parse_program(text.replace("v=10mm/s", "v=1mm/s"), "weld_slow.pnd")
    full = plan_program(program, ur5)
    slim = plan_program(program, ur5, keep_samples=False)
    assert slim.findings == full.findings
    assert slim.cycle_time == full.cycle_time
    for a, b in zip(slim.segments, full.segments, strict=True):
        np.testing.assert_array_equal(a.q_end, b.q_end)


def test_the_follower_unwraps_by_whole_turns(ur5):
    """A LIN turning the tool about its axis across joint 6's +-pi: joint 6 goes on past pi
    (no jump), every sample is its branch's closed-form value plus whole turns, and reaches
    its pose."""
    q0 = np.radians([-60.0, -90.0, 90.0, -90.0, -90.0, 170.0])
    T0 = ur5.fk(q0)
    turn = transform_from_xyz_abc(0.0, 0.0, 0.0, np.radians(40.0), 0.0, 0.0)  # A: about z
    traj = lin_motion(ur5, q0, T0 @ turn, speed=0.1, acceleration=1.0).trajectory()
    assert traj.ok, traj.findings
    q = traj.q
    assert np.abs(np.diff(q, axis=0)).max() < 0.05
    assert q[:, 5].max() > np.pi + 0.3  # past the cut, unwrapped
    branch = (q + np.pi) % (2 * np.pi) - np.pi  # the closed form's values, in (-pi, pi]
    turns = (q - branch) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    tcp, _ = ur5.sample(q)
    np.testing.assert_allclose(tcp, traj.tcp, atol=1e-12)
