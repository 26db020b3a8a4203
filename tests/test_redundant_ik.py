"""The closed form of 7R arms with a spherical shoulder and axes 5, 6 meeting (the Panda's
geometry, joint 7 the free parameter; pendant/kinematics/ik/redundant.py) against
Pinocchio's forward kinematics on random targets and seeds: every branch reproduces the
pose, Robot.ik succeeds within limits from nearby and random seeds and stays next to a nearby
seed, the recognition is by geometry (a Panda-like arm of other lengths and a tool is
recognised, one whose axes 5 and 6 miss each other falls back to the numeric solver)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from pendant import InvalidInputError, Robot, UnreachableError
from pendant.kinematics.ik import NumericSolver, RedundantSolver, recognise_redundant

LIMITS = [  # the Panda's [rad]
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
]
HALF_PI = math.pi / 2


def arm_urdf(
    d1=0.333,
    d3=0.316,
    a4=0.0825,
    d5=0.384,
    a7=0.088,
    flange=0.107,
    j6_x=0.0,
    tool=None,
    base_rpy=(0, 0, 0),
):
    """A 7R URDF of the Panda's structure (its modified DH parameters by default); `j6_x`
    moves axis 6 off axis 5, `tool` = (xyz, rpy) of a fixed TCP frame on the flange,
    `base_rpy` tilts the arm on its base (no axis along a base axis)."""
    origins = [
        ((0, 0, d1), base_rpy),
        ((0, 0, 0), (-HALF_PI, 0, 0)),
        ((0, -d3, 0), (HALF_PI, 0, 0)),
        ((a4, 0, 0), (HALF_PI, 0, 0)),
        ((-a4, d5, 0), (-HALF_PI, 0, 0)),
        ((j6_x, 0, 0), (HALF_PI, 0, 0)),
        ((a7, 0, 0), (HALF_PI, 0, 0)),
    ]
    parts = ["<robot name='seven'><link name='link0'/>"]
    for i, ((xyz, rpy), (lo, hi)) in enumerate(zip(origins, LIMITS, strict=True), start=1):
        parts.append(
            f"<link name='link{i}'/><joint name='j{i}' type='revolute'>"
            f"<parent link='link{i - 1}'/><child link='link{i}'/>"
            f"<origin xyz='{' '.join(map(str, xyz))}' rpy='{' '.join(map(str, rpy))}'/>"
            f"<axis xyz='0 0 1'/><limit lower='{lo}' upper='{hi}' velocity='2' effort='1'/>"
            "</joint>"
        )
    xyz, rpy = tool or ((0, 0, 0), (0, 0, 0))
    parts.append(
        "<link name='flange'/><joint name='jf' type='fixed'><parent link='link7'/>"
        f"<child link='flange'/><origin xyz='0 0 {flange}'/></joint>"
        "<link name='tcp'/><joint name='jt' type='fixed'><parent link='flange'/>"
        f"<child link='tcp'/><origin xyz='{' '.join(map(str, xyz))}' "
        f"rpy='{' '.join(map(str, rpy))}'/></joint></robot>"
    )
    return "".join(parts)


def load(tmp_path, **kw) -> Robot:
    p = tmp_path / "seven.urdf"
    p.write_text(arm_urdf(**kw))
    return Robot.load(p, tcp_frame="tcp")


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


def random_q(robot, rng, n):
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(n, robot.dof))


def pose_errors(robot, q, T):
    """(position [m], orientation [rad]) error of the TCP at q from T, by Pinocchio."""
    F = robot.fk(q)
    return float(np.linalg.norm(F[:3, 3] - T[:3, 3])), float(
        np.linalg.norm(pin.log3(F[:3, :3].T @ T[:3, :3]))
    )


def wrapped(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def test_the_panda_is_recognised_and_others_are_not(panda):
    assert isinstance(panda.solver, RedundantSolver)
    assert panda.closed_form_family == "spherical-shoulder-7r"
    for name in ("ur5", "irb120", "rr_planar"):
        robot = Robot.load(name)
        assert not isinstance(robot.solver, RedundantSolver)
        chain = (
            robot.solver.numeric.chain if hasattr(robot.solver, "numeric") else robot.solver.chain
        )
        assert recognise_redundant(chain.model, chain.frame_id) is None


def test_every_branch_reproduces_the_pose_and_one_is_the_sample(panda):
    ik = panda.solver.redundant
    rng = np.random.default_rng(1)
    found = 0
    for q in random_q(panda, rng, 200):
        T = panda.fk(q)
        rows = ik.branches(T, float(q[6]))
        assert rows and len(rows) <= 8
        for row in rows:
            assert np.abs(panda.fk(np.array(row)) - T).max() <= 1e-9
        found += np.abs(wrapped(np.array(rows) - q)).max(axis=1).min() <= 1e-7
    assert found >= 198  # all but (nearly) singular samples


def test_the_greedy_branch_is_one_of_the_branches(panda):
    ik = panda.solver.redundant
    rng = np.random.default_rng(2)
    for q in random_q(panda, rng, 200):
        T = panda.fk(q)
        seed = q + rng.uniform(-0.01, 0.01, 7)
        row = ik.near(ik.pose(T), float(seed[6]), seed.tolist())
        if row is None:
            continue
        rows = np.array(ik.branches(T, float(seed[6])))
        assert np.abs(wrapped(rows - np.array(row))).max(axis=1).min() <= 1e-9


def test_the_distance_polynomial_in_q7(panda):
    """|G W - S|^2 = P + Q cos q7 + R sin q7 (what the joint-7 sweep solves)."""
    ik = panda.solver.redundant
    rng = np.random.default_rng(3)
    S, W = np.array(ik.S), np.array(ik.W)
    for q in random_q(panda, rng, 50):
        T = panda.fk(q)
        P, Q, R = ik.distance2(T)
        for t in rng.uniform(-3, 3, 4):
            E7 = ik.forward(np.r_[np.zeros(6), t]) @ np.linalg.inv(ik.M)  # E7(t)
            G = T @ np.linalg.inv(ik.M) @ np.linalg.inv(E7)
            d2 = float(np.sum((G[:3, :3] @ W + G[:3, 3] - S) ** 2))
            assert d2 == pytest.approx(P + Q * math.cos(t) + R * math.sin(t), abs=1e-12)


@pytest.mark.parametrize("d", [0.001, 0.002, 0.01, 0.05])
def test_ik_from_nearby_seeds_succeeds_and_stays_next_to_the_seed(panda, d):
    rng = np.random.default_rng(int(d * 1e4))
    for q_true in random_q(panda, rng, 150):
        T = panda.fk(q_true)
        seed = panda.clip(q_true + rng.uniform(-d, d, 7))
        q = panda.ik(T, seed)
        assert panda.within_limits(q)
        dp, dr = pose_errors(panda, q, T)
        assert dp <= 1e-6 and dr <= 1e-6
        # next to the seed: the solution the seed is near, not another branch
        assert np.abs(q - seed).max() <= 0.01 + 20 * d


def test_ik_from_random_seeds_succeeds(panda):
    rng = np.random.default_rng(4)
    ok = 0
    n = 300
    for q_true in random_q(panda, rng, n):
        T = panda.fk(q_true)
        try:
            q = panda.ik(T, random_q(panda, rng, 1)[0])
        except UnreachableError:
            continue
        assert panda.within_limits(q)
        dp, dr = pose_errors(panda, q, T)
        assert dp <= 1e-6 and dr <= 1e-6
        ok += 1
    assert ok >= n - 1  # >= 99.7 % (issue 15: 99.9 % over the benchmark's 1000)


def test_the_seventh_joint_is_held_at_a_nearby_seeds_value(panda):
    """From a nearby seed away from singularities, joint 7 is where the seed has it (the
    documented choice of the free parameter), within its limits."""
    rng = np.random.default_rng(5)
    held = 0
    for q_true in random_q(panda, rng, 100):
        T = panda.fk(q_true)
        seed = panda.clip(q_true + rng.uniform(-0.001, 0.001, 7))
        held += panda.ik(T, seed)[6] == seed[6]
    assert held >= 90


def test_the_joint7_sweep_finds_a_solution_where_the_seeds_value_has_none(panda):
    solver = panda.solver
    rng = np.random.default_rng(6)
    swept = 0
    for q_true in random_q(panda, rng, 60):
        T = panda.fk(q_true)
        seed = random_q(panda, rng, 1)[0]
        pose = solver.redundant.pose(T)
        if solver._nearest(pose, float(seed[6]), seed.tolist()) is None:
            swept += 1
            q = solver.solve(T, seed)
            assert q is not None and panda.within_limits(q)
            assert pose_errors(panda, q, T)[0] <= 1e-6
    assert swept >= 10  # not vacuous


def test_a_panda_like_arm_of_other_lengths_with_a_tool_is_recognised(tmp_path):
    robot = load(
        tmp_path,
        d1=0.3,
        d3=0.4,
        a4=0.1,
        d5=0.35,
        a7=0.07,
        flange=0.12,
        tool=((0.02, -0.03, 0.15), (0.3, -0.2, 0.1)),
    )
    assert isinstance(robot.solver, RedundantSolver)
    rng = np.random.default_rng(7)
    for q_true in random_q(robot, rng, 40):
        T = robot.fk(q_true)
        for seed in (robot.clip(q_true + rng.uniform(-0.01, 0.01, 7)), random_q(robot, rng, 1)[0]):
            q = robot.ik(T, seed)
            dp, dr = pose_errors(robot, q, T)
            assert robot.within_limits(q) and dp <= 1e-6 and dr <= 1e-6


def test_an_arm_whose_axes_5_and_6_miss_falls_back_to_newton(tmp_path):
    robot = load(tmp_path, j6_x=0.02)
    assert isinstance(robot.solver, NumericSolver)
    assert robot.closed_form_family is None
    rng = np.random.default_rng(8)
    for q_true in random_q(robot, rng, 10):
        T = robot.fk(q_true)
        q = robot.ik(T, robot.clip(q_true + 0.01))
        dp, dr = pose_errors(robot, q, T)
        assert robot.within_limits(q) and dp <= 1e-6 and dr <= 1e-6


def test_paths_on_the_panda_are_continuous(panda):
    """ik_path (LIN, CIRC) is Newton from sample to sample: joint 7 moves as the path needs,
    without jumps."""
    rng = np.random.default_rng(9)
    q0 = panda.home + rng.uniform(-0.3, 0.3, 7)
    T0 = panda.fk(q0)
    T_path = np.repeat(T0[None], 60, axis=0)
    T_path[:, 0, 3] += np.linspace(0.0, 0.15, 60)
    res = panda.ik_path(T_path, q0)
    assert res.failed_at is None
    assert np.abs(np.diff(res.q, axis=0)).max() < 0.05
    for q, T in zip(res.q, T_path, strict=True):
        dp, dr = pose_errors(panda, q, T)
        assert dp <= 1e-6 and dr <= 1e-6


def fast_and_general(robot, T, seed):
    """(try_solve's answer, solve's answer) for one target and seed."""
    return robot.solver.try_solve(T, seed), robot.solver.solve(T, seed)


def at_limits(robot, rng, n):
    """Random joint values with a few joints exactly at a limit."""
    q = random_q(robot, rng, n)
    for row in q:
        for i in rng.choice(7, size=3, replace=False):
            row[i] = robot.lower_limits[i] if rng.random() < 0.5 else robot.upper_limits[i]
    return q


def check_fast_path_equals_general_path(robot, rng, n):
    """try_solve (Robot.ik's generated fast path) gives solve's answer bit for bit, from
    seeds near and far, at the joint limits; it decides nearly every case itself."""
    decided = total = 0
    lo, hi = robot.lower_limits, robot.upper_limits
    for q_true in np.concatenate([random_q(robot, rng, n), at_limits(robot, rng, n)]):
        T = robot.fk(q_true)
        seeds = [np.clip(q_true + rng.uniform(-d, d, 7), lo, hi) for d in (0.001, 0.01, 0.05)]
        seeds += [random_q(robot, rng, 1)[0], q_true.copy(), robot.home]
        seeds.append(np.where(rng.random(7) < 0.5, lo, hi))  # a seed at the limits
        for seed in seeds:
            fast, general = fast_and_general(robot, T, seed)
            total += 1
            if fast is None:
                continue
            decided += 1
            assert general is not None
            assert fast.tobytes() == general.tobytes(), (q_true, seed, fast, general)
            assert robot.within_limits(fast)
            dp, dr = pose_errors(robot, fast, T)
            assert dp <= 1e-6 and dr <= 1e-6
    assert decided >= 0.95 * total  # the rest: the numeric solver (restarts) decides


def test_the_fast_path_equals_the_general_path_on_the_panda(panda):
    check_fast_path_equals_general_path(panda, np.random.default_rng(10), 150)
    assert "def try_solve" in panda.solver.try_solve_source  # the generated function ran


def test_the_fast_path_equals_the_general_path_on_a_tilted_arm_with_a_tool(tmp_path):
    """No axis along a base axis (the general rotations and angles of the generated code)
    and a TCP off the flange."""
    robot = load(tmp_path, base_rpy=(0.3, -0.2, 0.7), tool=((0.02, -0.03, 0.15), (0.3, -0.2, 0.1)))
    assert isinstance(robot.solver, RedundantSolver)
    check_fast_path_equals_general_path(robot, np.random.default_rng(11), 40)
    assert "_atan2(" in robot.solver.try_solve_source


def test_robot_ik_takes_the_fast_path_and_its_answer(panda):
    rng = np.random.default_rng(12)
    for q_true in random_q(panda, rng, 50):
        T = panda.fk(q_true)
        seed = panda.clip(q_true + rng.uniform(-0.002, 0.002, 7))
        q = panda.ik(T, seed)
        assert q.tobytes() == panda.solver.solve(T, seed).tobytes()


def test_the_fast_path_leaves_invalid_arguments_to_robot_ik(panda):
    """What try_solve does not accept (other types, shapes, invalid values, beyond the
    reach) is None, and Robot.ik's checks raise their usual errors."""
    solver = panda.solver
    q0 = panda.home
    T = panda.fk(q0)
    assert solver.try_solve(T, q0) is not None
    bad_poses = []
    for i, j, v in ((0, 3, math.nan), (1, 3, math.inf), (3, 3, 2.0), (0, 0, 1.1)):
        B = T.copy()
        B[i, j] = v
        bad_poses.append(B)
    bad_poses.append(np.diag([1.0, 1.0, -1.0, 1.0]))  # a reflection
    for B in bad_poses:
        assert solver.try_solve(B, q0) is None
        with pytest.raises(InvalidInputError):
            panda.ik(B, q0)
    for seed in (q0[:6], np.r_[q0[:6], math.nan], q0.astype(np.float32), q0.tolist()):
        assert solver.try_solve(T, seed) is None
    for seed in (q0[:6], np.r_[q0[:6], math.nan]):
        with pytest.raises(InvalidInputError):
            panda.ik(T, seed)
    assert solver.try_solve(T.astype(np.float32), q0) is None
    assert solver.try_solve(T[:3], q0) is None
    far = T.copy()
    far[0, 3] = 1e200
    assert solver.try_solve(far, q0) is None
    with pytest.raises(UnreachableError):
        panda.ik(far, q0)
    # the lists and float32 arrays the fast path leaves are solved by the general path
    assert np.allclose(panda.ik(T.tolist(), q0.tolist()), solver.solve(T, q0), atol=1e-9)
