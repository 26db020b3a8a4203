"""Memory and time grow with a program's text, not with its cycle time (issue #10).

Absurd values are findings at their line and column; a WAIT is two samples, a PTP its
endpoints and profile, a slow LIN at most MAX_MOTION_SAMPLES samples; planning stops at the
documented limits; ``pendant check`` of worst cases is measured in a subprocess against a
memory and a time bound; the web pendant's preview of a day-long WAIT stays small.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from pendant import Robot, cli
from pendant.execution import Interpreter, PlanningLimits, plan_program
from pendant.language import LIMITS, parse_program
from pendant.motion import (
    MAX_MOTION_SAMPLES,
    MotionOptions,
    PtpTrajectory,
    lin_motion,
    plan_lin,
    ptp_trajectory,
)
from pendant.motion.checks import singularity_findings

ROOT = Path(__file__).resolve().parent.parent

# a 200 mm LIN of the demo program (pen tip on tool0)
CORNERS = """\
ROBOT ur5
POINT c1 = J(-39.856, -106.659, 108.708, -92.048, -90, -129.856)
POINT c2 = J(-26.293, -80.045, 83.767, -93.722, -90, -116.293)
PTP c1
"""
AB = "POINT a = J(0, -90, 90, -90, -90, 0)\nPOINT b = J(10, -80, 80, -90, -90, 0)\n"

PROGRAM = "ROBOT ur5\nPOINT a = J(0, -90, 90, -90, -90, 0)\nPTP a\nWAIT 86000s\nPTP a\n"
"""The web pendant's program (the ``app`` fixture): a dwell of almost a day (the longest
program is 24 h)."""


def check(capsys, text: str, tmp_path: Path, *args) -> tuple[int, str]:
    path = tmp_path / "p.pnd"
    path.write_text(text)
    status = cli.main(["check", str(path), *args])
    return status, capsys.readouterr().out


# ---------------------------------------------------------------- the issue's values
@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("WAIT 1e9s\n", "1:6", ["WAIT 1e9s", "0 to 86400 s (24 h)"]),
        ("WAIT 86401s\n", "1:6", ["0 to 86400 s"]),
        (AB + "PTP a\nPTP b v=1e-300%\n", "4:9", ["v=1e-300%", "1 to 100 %"]),
        (AB + "PTP b a=0.5%\n", "3:9", ["a=0.5%", "1 to 100 %"]),
        (CORNERS + "LIN c2 v=1e-300mm/s\n", "5:10", ["v=1e-300mm/s", "at least 0.1 mm/s"]),
        (CORNERS + "LIN c2 v=0.01mm/s\n", "5:10", ["v=0.01mm/s", "at least 0.1 mm/s"]),
        (CORNERS + "LIN c2 a=0.5mm/s2\n", "5:10", ["a=0.5mm/s2", "at least 1 mm/s2"]),
        (CORNERS + "CIRC c1 c2 angle=3601deg\n", "5:18", ["angle=3601deg", "3600 deg"]),
    ],
)
def test_an_absurd_value_is_a_unit_error_at_its_line_and_column(
    capsys, tmp_path, text, where, words
):
    t0 = time.perf_counter()
    status, out = check(capsys, text, tmp_path)
    assert time.perf_counter() - t0 < 5
    assert status == 1, out
    assert f"p.pnd:{where}: error: unit: " in out, out
    for w in words:
        assert w in out, out
    assert "Traceback" not in out


@pytest.mark.parametrize(
    "text",
    [
        "WAIT 86400s\n",
        AB + "PTP b v=1% a=1%\n",
        CORNERS + "LIN c2 v=0.1mm/s a=1mm/s2\n",
        AB + "CIRC J(0, -90, 80, -90, -90, 0) b angle=3600deg v=100mm/s\n",
    ],
)
def test_the_limits_themselves_are_allowed(text):
    assert parse_program(text).ok, parse_program(text).errors


def test_the_limits_are_one_table_in_si():
    assert LIMITS["PTP"]["v"].low == 0.01 and LIMITS["PTP"]["a"].high == 1.0
    assert LIMITS["LIN"]["v"].low == pytest.approx(1e-4)  # 0.1 mm/s
    assert LIMITS["CIRC"]["a"].low == pytest.approx(1e-3)  # 1 mm/s^2
    assert LIMITS["CIRC"]["angle"].high == pytest.approx(math.radians(3600))
    assert LIMITS["WAIT"]["time"].high == 86_400.0


def test_run_refuses_an_absurd_rate_at_once(capsys, tmp_path):
    path = tmp_path / "p.pnd"
    path.write_text("ROBOT ur5\nWAIT 1s\n")
    out = tmp_path / "o.csv"
    t0 = time.perf_counter()
    status = cli.main(["run", str(path), "--headless", "--rate", "1e9", "--csv", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and time.perf_counter() - t0 < 5
    assert "--rate must be a positive number of Hz, at most 1000, got 1000000000" in err
    assert not out.exists()
    assert cli.main(["run", str(path), "--headless", "--rate", "1000", "--csv", str(out)]) == 0


# ---------------------------------------------------------------- the representation
def test_a_wait_is_two_samples_and_plays_as_a_dwell(ur5):
    plan = plan_program(parse_program("ROBOT ur5\nWAIT 86400s\n"), ur5)
    (seg,) = plan.segments
    assert len(seg.trajectory) == 2 and seg.duration == 86_400.0
    assert plan.cycle_time == 86_400.0
    it = Interpreter(ur5, parse_program("ROBOT ur5\nWAIT 86400s\n"))
    it.start()
    np.testing.assert_array_equal(it.advance(40_000.0), ur5.home)
    it.advance(50_000.0)
    assert it.state == "done" and it.time == 86_400.0


def test_a_ptp_is_stored_as_its_profile_and_plays_as_its_samples(ur5):
    q0, q1 = ur5.home, ur5.home + np.radians([40, -20, 30, 10, 25, -60])
    ptp = ptp_trajectory(ur5, q0, q1, velocity=0.3, acceleration=0.5)
    assert isinstance(ptp, PtpTrajectory) and ptp.checked_samples < ptp.sample_count / 3
    dense = ptp.sampled()
    assert len(dense) == ptp.steps + 1 and dense.duration == ptp.duration
    rng = np.random.default_rng(0)
    for t in [0.0, ptp.dt, *rng.uniform(0, ptp.duration, 200), ptp.duration, 1e9, -1.0]:
        np.testing.assert_allclose(ptp.at(t), dense.at(t), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(ptp.at(ptp.duration), q1)
    # a slow one costs the same memory
    slow = ptp_trajectory(ur5, q0, q1, velocity=0.01, acceleration=0.01)
    assert slow.duration > 20 * ptp.duration and slow.sample_count > 8000
    assert len(slow.sampled(100)) == 100


def test_a_slow_lin_is_sampled_coarser_with_every_check(ur5):
    c1 = np.radians([-39.856, -106.659, 108.708, -92.048, -90, -129.856])
    T = ur5.fk(np.radians([-26.293, -80.045, 83.767, -93.722, -90, -116.293]))
    motion = lin_motion(ur5, c1, T, speed=1e-4, acceleration=1.0)  # 0.1 mm/s
    assert motion.duration == pytest.approx(2000, rel=0.05)  # about 200 mm
    assert motion.sample_count == MAX_MOTION_SAMPLES
    traj = motion.trajectory()
    assert len(traj) == MAX_MOTION_SAMPLES and traj.duration == motion.duration
    assert traj.ok and traj.max_deviation < 1e-6
    np.testing.assert_allclose(ur5.fk(traj.q[-1]), T, atol=1e-9)
    # fewer samples still: the same duration and end, the checks on every sample
    small = plan_lin(
        ur5, c1, T, speed=1e-4, acceleration=1.0, options=MotionOptions(max_samples=500)
    )
    assert len(small) == 500 and small.duration == traj.duration and small.ok
    np.testing.assert_allclose(small.q[-1], traj.q[-1], atol=1e-9)


@pytest.mark.parametrize("name", ["ur5", "irb120", "panda", "rr_planar", "rtt_cylindrical"])
def test_the_ptp_singularity_check_finds_what_every_control_period_finds(name):
    """The PTP check evaluates a grid and refines by a slope bound; on random PTPs, many of
    them through singular stretches, its findings are those of checking every sample."""
    robot = Robot.load(name)
    opt = MotionOptions()
    rng = np.random.default_rng(7)
    lo = np.maximum(robot.lower_limits, -2 * np.pi)
    hi = np.minimum(robot.upper_limits, 2 * np.pi)
    near = 0
    for i in range(40):
        q0 = rng.uniform(lo, hi)
        if robot.dof == 6 and i % 2 == 0:
            q0[4] = rng.normal(0.0, 0.05)  # near the wrist singularity
        q1 = np.clip(q0 + rng.normal(0.0, 0.6, robot.dof), lo, hi)
        ptp = ptp_trajectory(robot, q0, q1, velocity=rng.choice([1.0, 0.2]), options=opt)
        dense = ptp.sampled()
        want = singularity_findings(robot, dense.t, dense.q, dense.sigma_min, opt)
        got = [f for f in ptp.findings if f.code == "singularity"]
        assert [(f.message, f.time, f.data["start"], f.data["end"]) for f in got] == [
            (f.message, f.time, f.data["start"], f.data["end"]) for f in want
        ], (i, q0, q1)
        near += bool(want)
    if name in ("ur5", "irb120", "panda"):
        assert near >= 5  # the test does pass by singularities


# ---------------------------------------------------------------- planning limits
def test_planning_stops_at_the_cycle_time_limit(ur5):
    prog = parse_program(AB + "PTP a\nWAIT 10s\nWAIT 10s\n  WAIT 10s\nPTP b\n")
    plan = plan_program(prog, ur5, limits=PlanningLimits(cycle_time=25.0))
    (f,) = [f for f in plan.findings if f.severity == "error"]
    assert (f.code, f.line, f.col) == ("cycle-time", 6, 3)
    assert "25.000 s" in f.message and "planning stops here" in f.message
    assert not plan.complete and [s.line for s in plan.segments] == [3, 4, 5, 6]
    assert plan.segments[-1].duration == 0.0  # execution stops there


def test_planning_stops_at_the_ik_budget(ur5):
    prog = parse_program(CORNERS + "LIN c2\nLIN c1\nLIN c2 v=10mm/s\nPTP c1\n")
    plan = plan_program(prog, ur5, limits=PlanningLimits(ik_samples=600))  # two LINs
    (f,) = [f for f in plan.findings if f.severity == "error"]
    assert (f.code, f.line, f.col) == ("plan-limit", 7, 1)
    assert "inverse kinematics" in f.message and "600" in f.message
    assert [s.line for s in plan.segments] == [4, 5, 6, 7]


def test_planning_stops_after_so_many_errors(ur5):
    bad = "PTP J(0, -90, 200, -90, -90, 0)\n"
    prog = parse_program("ROBOT ur5\n" + bad * 5 + "PTP J(0, -90, 90, -90, -90, 0)\n")
    plan = plan_program(prog, ur5, limits=PlanningLimits(errors=3))
    codes = [(f.code, f.line) for f in plan.findings]
    assert codes == [("joint-limit", 2), ("joint-limit", 3), ("joint-limit", 4), ("plan-limit", 5)]


def test_planning_stops_at_the_ptp_check_budget(ur5):
    prog = parse_program(AB + "PTP a\nPTP b\nPTP a v=50%\nPTP b v=50%\n")
    plan = plan_program(prog, ur5, limits=PlanningLimits(ptp_samples=10))
    assert [f.code for f in plan.findings] == ["plan-limit"] and not plan.complete


def test_repeated_motions_are_planned_once(ur5):
    prog = parse_program("ROBOT ur5\n" + AB + "PTP a\nPTP b\n" * 500)
    plan = plan_program(prog, ur5)
    motions = {id(s.motion.profile) for s in plan.segments}
    assert len(motions) <= 3 and plan.complete
    assert plan.cycle_time == pytest.approx(sum(s.duration for s in plan.segments))


def test_a_check_remembers_every_motion_it_repeats(ur5, monkeypatch):
    """Planned without samples (``pendant check``), a LIN or CIRC is remembered as its summary
    (no samples held): twelve different slow LINs (27 000 samples, more than a plan keeps
    samples of) are each planned once however often the program repeats them; with samples
    kept, the memo holds at most its bound of samples, the least recently used going first."""
    from pendant.execution import planner

    made = []

    def counted(*args, **kwargs):
        made.append(kwargs["speed"])
        return lin_motion(*args, **kwargs)

    monkeypatch.setattr(planner, "lin_motion", counted)
    cycle = "PTP c1\n" + "".join(f"LIN c2 v={v}mm/s\nLIN c1 v={v}mm/s\n" for v in range(20, 26))
    prog = parse_program(CORNERS + cycle * 3)
    slim = plan_program(prog, ur5, keep_samples=False)
    assert slim.ok and len(made) == 12
    made.clear()
    full = plan_program(prog, ur5)
    assert 12 < len(made) <= 36  # the cycle does not fit in the memo's samples
    assert slim.findings == full.findings and slim.cycle_time == full.cycle_time


def test_the_plans_memo_forgets_the_least_recently_used_first(monkeypatch):
    """The memo of one plan, by itself: full (by entries or by samples), it drops the motion
    used longest ago, not everything and not the newest; a motion with more samples than it
    keeps is not kept; recalling a motion makes it the newest."""
    from pendant.execution import planner

    monkeypatch.setattr(planner, "_MEMO_ENTRIES", 3)
    monkeypatch.setattr(planner, "_MEMO_SAMPLES", 100)
    budget = planner._Budget(PlanningLimits())
    for key in "abc":
        assert budget.remember(key, key.upper(), samples=20) == key.upper()
    assert budget.recall("a") == "A"  # a is now the newest: b the oldest
    budget.remember("d", "D", samples=20)  # 3 entries at most: b goes
    assert budget.recall("b") is None
    assert [budget.recall(k) for k in "acd"] == ["A", "C", "D"]
    assert budget.memo_samples == 60
    budget.remember("e", "E", samples=70)  # 130 > 100 samples: a and c go (the oldest)
    assert list(budget.memo) == ["d", "e"] and budget.memo_samples == 90
    assert budget.remember("huge", "H", samples=101) == "H"  # not kept
    assert budget.recall("huge") is None and list(budget.memo) == ["d", "e"]
    assert budget.recall("missing") is None


def test_planning_without_samples_finds_the_same(ur5):
    """What ``pendant check`` keeps (summaries) says what the full plan says, for every
    example and broken program."""
    from pendant.check.commands import open_program

    paths = sorted((ROOT / "programs").glob("*.pnd")) + sorted(
        (ROOT / "tests/broken").glob("*.pnd")
    )
    for path in paths:
        program, robot, unusable = open_program(path)
        if unusable is not None:
            continue
        full = plan_program(program, robot)
        slim = plan_program(program, robot, keep_samples=False)
        assert slim.findings == full.findings, path.name
        assert slim.cycle_time == full.cycle_time and slim.complete == full.complete
        for a, b in zip(slim.segments, full.segments, strict=True):
            np.testing.assert_array_equal(a.q_end, b.q_end)


def test_the_check_report_has_no_cycle_time_when_planning_stopped(tmp_path):
    from pendant.check import check_program

    path = tmp_path / "p.pnd"
    path.write_text("ROBOT ur5\nWAIT 86400s\nWAIT 1s\n")
    report = check_program(path)
    assert [f.code for f in report.findings] == ["cycle-time"]
    assert report.cycle_time_s is None


def test_a_plan_is_drawn_in_bounded_samples(ur5):
    prog = parse_program("ROBOT ur5\n" + AB + "PTP a\nPTP b\nWAIT 1s\n" * 2000)
    plan = plan_program(prog, ur5)
    assert sum(s.motion.sample_count for s in plan.segments) > 100_000
    t0 = time.perf_counter()
    drawn = plan.sampled(5_000)
    assert len(drawn) <= 5_001 and drawn.duration == pytest.approx(plan.cycle_time)
    assert time.perf_counter() - t0 < 5
    head = plan.sampled(5_000, until=100.0)
    assert head.duration <= 100.0 + 1e-9 and len(head) <= 5_001


# ---------------------------------------------------------------- memory, measured
def _check_in_a_process(path: Path) -> tuple[float, float, str]:
    """(wall [s], peak RSS [MB], stdout) of ``pendant check PATH`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    with open(os.devnull, "wb") as null:
        proc = subprocess.Popen(
            [sys.executable, "-m", "pendant", "check", str(path)],
            stdout=subprocess.PIPE,
            stderr=null,
            cwd=ROOT,
            env=env,
        )
        out = proc.stdout.read().decode()
        _, _, usage = os.wait4(proc.pid, 0)
        proc.returncode = 0
        proc.stdout.close()
    return time.perf_counter() - t0, usage.ru_maxrss / 1024, out


RSS_BOUND = 350.0
"""[MB] A check process is 120 MB of interpreter, numpy, Pinocchio and robot before any
program; on main a WAIT 36000s needed 2.7 GB, a 200 mm LIN at 0.01 mm/s 12 GB."""


def test_check_of_worst_cases_stays_within_its_memory(tmp_path):
    cases = {
        # the longest dwell: 21.6 million control periods, and a longer program
        "waits": "ROBOT ur5\nWAIT 86400s\nWAIT 86400s\n",
        # the slowest LINs: 200 mm at 0.1 mm/s, 2000 s each, and back
        "slow": CORNERS + "LIN c2 v=0.1mm/s\nLIN c1 v=0.1mm/s\nLIN c2 v=0.1mm/s\n",
        # 20 000 PTPs among 300 points (hardly one repeated) at 1 % (each of many seconds),
        # until the 24 h of the longest program
        "ptps": _ptps_program(300, 20_000, seed=3),
    }
    expected = {"waits": "cycle-time", "slow": ": ok: ", "ptps": "cycle-time"}
    for name, text in cases.items():
        path = tmp_path / f"{name}.pnd"
        path.write_text(text)
        wall, rss, out = _check_in_a_process(path)
        assert rss < RSS_BOUND, (name, rss)
        assert wall < 45, (name, wall)
        assert expected[name] in out and "Traceback" not in out, out


def _ptps_program(points: int, ptps: int, *, seed: int) -> str:
    rng = np.random.default_rng(seed)
    robot = Robot.load("ur5")
    lines = ["ROBOT ur5"]
    for i in range(points):
        q = robot.home + rng.uniform(-0.6, 0.6, 6)
        lines.append(f"POINT p{i} = J({', '.join(f'{v:.3f}' for v in np.degrees(q))})")
    lines += [f"PTP p{rng.integers(points)} v=1%" for _ in range(ptps)]
    return "\n".join(lines) + "\n"


def test_run_writes_a_day_long_wait_in_a_few_rows(tmp_path, capsys):
    path = tmp_path / "p.pnd"
    path.write_text("ROBOT ur5\nPOINT b = J(10, -80, 80, -90, -90, 0)\nWAIT 86000s\nPTP b\n")
    out = tmp_path / "o.csv"
    t0 = time.perf_counter()
    assert cli.main(["run", str(path), "--headless", "--csv", str(out)]) == 0
    assert time.perf_counter() - t0 < 10
    rows = out.read_text().splitlines()[1:]
    lines = [int(r.split(",")[1]) for r in rows]
    assert lines.count(3) <= 3 and lines.count(4) > 10
    assert float(rows[-1].split(",")[0]) == pytest.approx(86_000 + 0.2, abs=0.1)


# ---------------------------------------------------------------- the web pendant
def test_the_controller_previews_a_day_long_wait_in_little_memory(ur5):
    from pendant.cell import Controller

    c = Controller(ur5, parse_program(PROGRAM), enabling_switch=False)
    tracemalloc.start()
    try:
        plan = c.plan_preview()
        drawn = plan.sampled(100_000)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert plan.ok and plan.cycle_time == pytest.approx(86_000.0, abs=1)
    assert peak < 20e6 and len(drawn) < 100
    # a WAIT beyond the limit is a finding of the preview, not a plan
    c2 = Controller(ur5, parse_program("ROBOT ur5\nWAIT 100000s\n"), enabling_switch=False)
    plan = c2.plan_preview()
    assert [(f.code, f.line, f.col) for f in plan.findings] == [("unit", 2, 6)]


def test_the_web_preview_of_a_day_long_wait_stays_small(app):
    tracemalloc.start()
    try:
        plan = app.update_preview()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert plan is not None and plan.ok
    assert plan.cycle_time == pytest.approx(86_000.0, abs=1)
    assert peak < 50e6


def test_the_issues_200_000_ptp_lines_are_checked_in_time_and_memory(tmp_path):
    """The issue's case: 200 000 PTP lines (1.2 MB) gave no result in 60 s. Now a result,
    within the bar for programs of their size (60 s, 500 MB)."""
    lines = ["ROBOT ur5", "POINT a = J(0, -90, 90, -90, -90, 0)"]
    lines += ["POINT b = J(30, -80, 80, -90, -90, 30)"]
    lines += ["PTP a" if k % 2 else "PTP b" for k in range(200_000)]
    path = tmp_path / "many.pnd"
    path.write_text("\n".join(lines) + "\n")
    assert path.stat().st_size > 1_000_000
    wall, rss, out = _check_in_a_process(path)
    assert ": ok: " in out and "Traceback" not in out, out[-2000:]
    assert rss < 500, rss
    assert wall < 60, wall
