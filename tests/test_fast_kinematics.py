"""The fast paths of the kinematics (issue 15) against the plain Pinocchio path, on random
inputs, for every shipped robot: batched FK and Jacobians of closed-form arms, the poses and
Jacobians ik_path hands on, and the nearest-branch selection of single-pose IK."""

from __future__ import annotations

import math
import zlib
from pathlib import Path

import numpy as np
import pytest

from pendant import Robot
from pendant.motion import MotionOptions, plan_lin
from pendant.motion.checks import sigma_min_of

ROBOTS = sorted(
    p.parent.name for p in (Path(__file__).resolve().parents[1] / "robots").glob("*/robot.toml")
)  # every shipped robot (a folder with a robot.toml; robots/meshkit.py is a tool)


def _random_q(robot, n, rng):
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -math.pi)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, math.pi)
    return rng.uniform(lo, hi, size=(n, robot.dof))


def _pinocchio_sample(robot, Q):
    """Poses and task Jacobians one configuration at a time, by Pinocchio (Robot.fk and
    Robot.jacobian)."""
    tcp = np.array([robot.fk(q) for q in Q])
    J = np.array([robot.jacobian(q)[list(robot.task_rows)] for q in Q])
    return tcp, J


def test_every_shipped_robot_is_covered():
    assert {"ur5", "irb120", "panda"} <= set(ROBOTS)
    assert len(ROBOTS) >= 8


@pytest.mark.parametrize("name", ROBOTS)
def test_sample_and_positions_equal_pinocchio(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    Q = _random_q(robot, 200, rng)
    tcp, J = robot.sample(Q)
    tcp_ref, J_ref = _pinocchio_sample(robot, Q)
    assert tcp.shape == tcp_ref.shape and J.shape == J_ref.shape
    assert np.abs(tcp - tcp_ref).max() <= 1e-12
    assert np.abs(J - J_ref).max() <= 1e-12
    assert np.abs(robot.fk_positions(Q) - tcp_ref[:, :3, 3]).max() <= 1e-12
    # one sample, and wide joint values (several turns) too
    Q_wide = rng.uniform(-4 * math.pi, 4 * math.pi, size=(50, robot.dof))
    Q_wide[:, ~robot.revolute] = Q[:50, ~robot.revolute]
    for Qs in (Q[:1], Q_wide):
        tcp, J = robot.sample(Qs)
        tcp_ref, J_ref = _pinocchio_sample(robot, Qs)
        assert np.abs(tcp - tcp_ref).max() <= 1e-12
        assert np.abs(J - J_ref).max() <= 1e-12


def test_the_closed_form_arms_use_the_batched_path():
    for name in ("ur5", "irb120", "kr6_r900", "ur3", "ur10"):
        robot = Robot.load(name)
        cf = robot.solver.closed_form
        Q = _random_q(robot, 30, np.random.default_rng(3))
        T, J = cf.forward_jacobian(Q)
        assert np.array_equal(T, cf.forward(Q))
        tcp, Js = robot.sample(Q)
        assert np.array_equal(tcp, T) and np.array_equal(Js, J)


@pytest.mark.parametrize("name", ROBOTS)
def test_ik_path_hands_on_poses_and_jacobians_equal_to_pinocchio(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(11)
    q0 = _random_q(robot, 1, rng)[0]
    # a short joint-space sweep mapped to poses: every sample has a solution
    Q = q0 + np.linspace(0.0, 0.2, 40)[:, None] * rng.uniform(-1, 1, robot.dof)
    Q = np.clip(Q, robot.lower_limits, robot.upper_limits)
    T_path = np.array([robot.fk(q) for q in Q])
    res = robot.ik_path(T_path, q0)
    if res.tcp is None:  # Newton's path (numeric arms, and the 7R Panda's paths)
        assert getattr(robot.solver, "closed_form", None) is None
        return
    tcp_ref, J_ref = _pinocchio_sample(robot, res.q)
    assert np.abs(res.tcp - tcp_ref).max() <= 1e-12
    assert np.abs(res.jacobian - J_ref).max() <= 1e-12


@pytest.mark.parametrize("name", ["ur5", "irb120"])
def test_lin_poses_and_sigma_equal_the_plain_path(name):
    robot = Robot.load(name)
    q0 = robot.home + np.array([0.3, -0.4, 0.5, 0.2, 0.6, 0.1])
    T1 = robot.fk(q0)
    T1[:3, 3] += [0.05, 0.08, -0.04]
    traj = plan_lin(robot, q0, T1, speed=0.5, acceleration=2.0, options=MotionOptions(dt=0.004))
    assert len(traj) > 20
    tcp_ref, J_ref = _pinocchio_sample(robot, traj.q)
    assert np.abs(traj.tcp - tcp_ref).max() <= 1e-12
    sigma_ref = np.array([robot.singularity(q).sigma_min for q in traj.q])
    assert np.abs(traj.sigma_min - sigma_ref).max() <= 1e-7
    assert np.abs(sigma_min_of(J_ref) - traj.sigma_min).max() <= 1e-12


def _nearest_reference(robot, T, seed):
    """The solution nearest `seed` (distance weighted by 1 / velocity limit) among every
    branch of the closed form shifted by whole turns within the limits, by enumeration."""
    w = 1.0 / robot.velocity_limits
    lo, hi = robot.lower_limits, robot.upper_limits
    best, best_d = None, math.inf
    for row in robot.solver.closed_form.solutions(T):
        if np.isnan(row).any():
            continue
        q = np.empty(6)
        for i in range(6):
            cands = [row[i] + k * 2 * math.pi for k in range(-4, 5)]
            cands = [c for c in cands if lo[i] - 1e-9 <= c <= hi[i] + 1e-9]
            if not cands:
                break
            q[i] = min(cands, key=lambda c, i=i: abs(c - seed[i]))
        else:
            d = float(np.sum(((q - seed) * w) ** 2))
            if d < best_d:
                best, best_d = q, d
    return best, best_d


@pytest.mark.parametrize("name", ["ur5", "irb120", "kr6_r900", "ur3", "ur10"])
def test_single_pose_ik_is_the_nearest_branch(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(5)
    w = 1.0 / robot.velocity_limits
    Q = _random_q(robot, 300, rng)
    for k, q_true in enumerate(Q):
        T = robot.fk(q_true)
        if k % 3 == 0:
            seed = _random_q(robot, 1, rng)[0]  # far: any branch, shifted turns
        elif k % 3 == 1:
            seed = q_true + rng.uniform(-0.05, 0.05, 6)  # nearby
        else:  # near the limits, where the turn nearest the seed may be outside them
            seed = np.where(rng.random(6) < 0.5, robot.lower_limits, robot.upper_limits)
            seed = seed + rng.uniform(-0.02, 0.02, 6)
        seed = np.clip(seed, robot.lower_limits, robot.upper_limits)
        q = robot.ik(T, seed)
        ref, ref_d = _nearest_reference(robot, T, seed)
        assert ref is not None
        d = float(np.sum(((q - seed) * w) ** 2))
        assert d <= ref_d + 1e-9, (k, q, ref)
        assert np.abs(robot.fk(q) - T).max() <= 1e-6
        assert robot.within_limits(q)


CLOSED_FORM = ["ur5", "irb120", "kr6_r900", "ur3", "ur10"]


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_one_branch_is_the_same_numbers_as_its_row_and_bounds_the_others(name):
    robot = Robot.load(name)
    cf = robot.solver.closed_form
    rng = np.random.default_rng(2)
    Q = rng.uniform(-3, 3, (600, 6))
    Q[:60, 4] = rng.uniform(-1e-3, 1e-3, 60)  # near the wrist singularity
    Q[60:90, 2] = 0.0  # stretched elbow, for the arms whose zero is stretched
    T = cf.forward(Q)
    full = cf.solutions_batch(T)
    for b in range(8):
        q, sep = cf.branch_batch(T, b)
        assert np.array_equal(q, full[:, b], equal_nan=True)
        others = np.delete(full, b, axis=1)
        d = np.abs(others - q[:, None])
        d = np.minimum(d, 2 * np.pi - d)
        dist = np.sqrt(np.sum(d * d, axis=2))
        dist[np.isnan(dist)] = np.inf
        ok = np.isfinite(q).all(axis=1)
        assert ok.sum() > 100
        assert np.all(sep[ok] <= dist[ok].min(axis=1) + 1e-12)


def _follow_all_branches(solver, T_path, seed, monkeypatch):
    """The path by the eight-branch follower alone (the one-branch shortcut off)."""
    with monkeypatch.context() as m:
        m.setattr(type(solver), "_follow_one_branch", lambda self, T, s: None)
        return solver.solve_path(T_path, seed)


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_path_ik_equals_the_eight_branch_follower(name, monkeypatch):
    robot = Robot.load(name)
    solver = robot.solver
    rng = np.random.default_rng(4)
    taken = 0
    for trial in range(60):
        q0 = rng.uniform(robot.lower_limits * 0.5, robot.upper_limits * 0.5)
        if trial % 4 == 0:
            q0[4] = rng.uniform(-0.03, 0.03)  # through the wrist singularity
        q1 = q0 + rng.uniform(-0.8, 0.8, 6)
        Q = q0 + np.linspace(0.0, 1.0, 150)[:, None] * (q1 - q0)
        T_path = solver.closed_form.forward(Q)
        seed = q0 + rng.uniform(-0.01, 0.01, 6)
        taken += solver._follow_one_branch(T_path, seed) is not None
        fast = robot.ik_path(T_path, seed)
        slow = _follow_all_branches(solver, T_path, seed, monkeypatch)
        assert np.array_equal(fast.q, slow.q)
        assert (fast.failed_at, fast.reason, fast.joint) == (
            slow.failed_at,
            slow.reason,
            slow.joint,
        )
    assert 10 < taken < 60  # both ways were exercised


def test_the_newton_solve_equals_numpys():
    from pendant.kinematics.ik.numeric import _spd_solve

    rng = np.random.default_rng(8)
    for n in (1, 2, 3, 6):
        J = rng.standard_normal((n, 7))
        A = J @ J.T + 1e-8 * np.eye(n)
        b = rng.standard_normal(n)
        np.testing.assert_allclose(_spd_solve(A, b), np.linalg.solve(A, b), rtol=1e-9, atol=1e-12)
    A = np.diag([1.0, -2.0, 3.0])  # not positive definite: LU instead
    np.testing.assert_array_equal(_spd_solve(A, np.ones(3)), np.linalg.solve(A, np.ones(3)))


@pytest.mark.parametrize("name", ROBOTS)
def test_numeric_newton_reaches_pinocchios_pose(name):
    """The numeric solver (every robot has one: the closed forms' fallback) from a nearby
    seed: Pinocchio's FK at its answer is the target within the solver's tolerance."""
    robot = Robot.load(name)
    numeric = getattr(robot.solver, "numeric", robot.solver)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 1)
    solved = 0
    for q_true in _random_q(robot, 40, rng):
        T = robot.fk(q_true)
        seed = np.clip(
            q_true + rng.uniform(-0.02, 0.02, robot.dof), robot.lower_limits, robot.upper_limits
        )
        q = numeric.newton(T, seed, 100)
        if q is None:
            continue
        solved += 1
        assert robot.within_limits(q)
        dp = np.linalg.norm(robot.fk(q)[:3, 3] - T[:3, 3])
        assert dp <= 1e-6
        if robot.full_pose:
            assert np.abs(robot.fk(q)[:3, :3] - T[:3, :3]).max() <= 1e-6
    assert solved >= 36


#: the six-axis closed forms (the Panda's seven-axis one: tests/test_redundant_ik.py)
CLOSED_FORM_SHIPPED = [
    n for n in ROBOTS if Robot.load(n).closed_form_family in ("ur", "spherical-wrist")
]


def test_every_closed_form_robot_is_searched():
    assert {"ur5", "irb120", "kr6_r900", "ur3", "ur10"} <= set(CLOSED_FORM_SHIPPED)


def _singular_poses(robot, rng, n):
    """Poses at or next to the singularities of the closed form: wrist (q5 = 0 or 1e-9
    away), elbow stretched (the canonical elbow angle at its two-link arm's zero), and the
    shoulder (the wrist point at the distance of the shoulder offset from axis 1, where the
    two shoulder solutions meet)."""
    cf = robot.solver.closed_form
    lo = np.maximum(robot.lower_limits, -2 * np.pi)
    hi = np.minimum(robot.upper_limits, 2 * np.pi)
    Q = rng.uniform(lo, hi, size=(n, 6))
    Q[0::4, 4] = 0.0
    Q[1::4, 4] = rng.choice([-1e-9, 1e-9, 1e-7], size=len(Q[1::4]))
    Q[2::4, 2] = cf.q_home[2] + cf.q_sign[2] * cf._s[22]  # phi3 = phi0: stretched elbow
    poses = [robot.fk(q) for q in Q]
    # the shoulder: move the point the shoulder equation reaches to rw = |kk| (the same
    # orientation); T = (R, p) with w = R_B^T (R t + p) - R_B^T p_B in the canonical frame
    RB, pB = cf.base_rotation, cf.base_origin
    t, kk = np.array(cf._s[12:15]), abs(cf._s[15])
    for T in list(poses[3::4]):
        for r in (kk, kk + 1e-10, max(kk - 1e-10, 0.0)):
            Tc = np.eye(4)
            Tc[:3, :3] = RB.T @ T[:3, :3]
            Tc[:3, 3] = RB.T @ (T[:3, 3] - pB)
            w = Tc[:3, :3] @ t + Tc[:3, 3] - np.array(cf._s[0:3])
            rw = math.hypot(w[0], w[1])
            scale = r / rw if rw > 0 else 0.0
            shift = np.array([w[0] * (scale - 1.0), w[1] * (scale - 1.0), 0.0])
            T2 = T.copy()
            T2[:3, 3] = T[:3, 3] + RB @ shift
            poses.append(T2)
    return poses


@pytest.mark.parametrize("name", CLOSED_FORM_SHIPPED)
def test_the_nearest_branch_search_equals_the_enumeration(name):
    """ClosedFormIK.nearest (branch and bound) gives the same list of floats as the
    enumeration of all eight branches, or None with it, and the code generated for the arm
    (compile_nearest) the same bits: random poses, singular ones, seeds 1 mrad to half a turn
    away, random, at the limits and just beyond them."""
    robot = Robot.load(name)
    cf = robot.solver.closed_form
    limits = robot.solver._limits
    generated = cf.compile_nearest(limits)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 7)
    lo_l, hi_l = robot.lower_limits, robot.upper_limits
    lo = np.maximum(lo_l, -2 * np.pi)
    hi = np.minimum(hi_l, 2 * np.pi)
    Q = rng.uniform(lo, hi, size=(600, 6))
    poses = [robot.fk(q) for q in Q] + _singular_poses(robot, rng, 200)
    found = none = 0
    for k, T in enumerate(poses):
        q_true = Q[k] if k < len(Q) else rng.uniform(lo, hi)
        kind = k % 6
        if kind == 0:
            seed = q_true + rng.uniform(-1e-3, 1e-3, 6)
        elif kind == 1:
            seed = q_true + rng.uniform(-0.05, 0.05, 6)
        elif kind == 2:
            seed = q_true + rng.uniform(-3.2, 3.2, 6)
        elif kind == 3:
            seed = rng.uniform(lo, hi)
        elif kind == 4:  # at a limit, exactly or within the 1e-9 slack
            seed = np.where(rng.random(6) < 0.5, lo_l, hi_l)
            seed = seed + rng.choice([0.0, -1e-9, 1e-9, -5e-10], size=6)
        else:  # between the limits and a turn: whole turns and one-sided fits decide
            seed = np.where(rng.random(6) < 0.5, lo + 0.01, hi - 0.01)
        seed = seed.tolist()
        fast = cf.nearest(T, seed, limits)
        ref = cf.nearest_enumerated(T, seed, limits)
        assert fast == ref, (k, fast, ref)
        # the floats the Robot hands on give the same answer as the array
        assert cf.nearest(T.ravel().tolist(), seed, limits) == fast
        # the generated code: the same floats, bit for bit (signed zeros too)
        assert _bits(generated(T.ravel().tolist(), seed)) == _bits(fast), (k, fast)
        if fast is None:
            none += 1
        else:
            found += 1
            assert all(lo_x <= v <= hi_x for v, (*_, lo_x, hi_x) in zip(fast, limits, strict=True))
    assert found > 600
    assert none < len(poses) // 3


@pytest.mark.parametrize("name", CLOSED_FORM_SHIPPED)
def test_robot_ik_returns_the_enumerations_choice_verified(name):
    """Robot.ik (checks, the search, one Pinocchio FK) returns the enumeration's choice
    when it verifies, and refuses like before what has no solution within the limits."""
    from pendant import UnreachableError

    robot = Robot.load(name)
    cf = robot.solver.closed_form
    limits = robot.solver._limits
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 9)
    for k, q_true in enumerate(_random_q(robot, 150, rng)):
        T = robot.fk(q_true)
        d = (1e-3, 0.05, 3.0)[k % 3]
        seed = np.clip(q_true + rng.uniform(-d, d, 6), robot.lower_limits, robot.upper_limits)
        ref = cf.nearest_enumerated(T, seed.tolist(), limits)
        assert ref is not None
        q = robot.ik(T, seed)
        assert q.tolist() == ref
        assert np.abs(robot.fk(q) - T).max() <= 1e-6
    T = robot.fk(robot.home)
    T[:3, 3] += [10.0, 0.0, 0.0]
    with pytest.raises(UnreachableError):
        robot.ik(T, robot.home)


def test_the_transform_check_keeps_its_messages():
    from pendant import InvalidInputError
    from pendant.kinematics.checks import check_transform, check_transform_floats

    T = np.eye(4)
    T[:3, 3] = [0.3, -0.2, 0.1]
    a, floats = check_transform_floats(T, "T")
    assert a is T and floats == T.ravel().tolist()
    assert check_transform(T.tolist(), "T").tolist() == T.tolist()

    def message(B):
        with pytest.raises(InvalidInputError) as info:
            check_transform(B, "T")
        return str(info.value)

    for idx in [(0, 0), (1, 2), (2, 1), (0, 3), (2, 3)]:
        for bad in (np.nan, np.inf, -np.inf):
            B = T.copy()
            B[idx] = bad
            assert "values must be finite" in message(B)
            B[3, 0] = 1.0  # a wrong last row too: the non-finite value is named first
            assert "values must be finite" in message(B)
    B = T.copy()
    B[3] = [0.0, 0.0, 0.0, 2.0]
    assert "last row" in message(B)
    B = T.copy()
    B[0, 0] = 1.0 + 2e-6
    assert "not a rotation matrix" in message(B)
    B = T.copy()
    B[0, 1] = 2e-6
    assert "not a rotation matrix" in message(B)
    B = T.copy()
    B[0, 0] = 1.0 + 4e-7  # |column|^2 - 1 within 1e-6
    check_transform(B, "T")
    B = T.copy()
    B[0, 0] = 1e200  # finite but absurd: not a rotation
    assert "not a rotation matrix" in message(B)
    B = T.copy()
    B[:3, 3] = [1e308, -1e308, 1e308]  # far, not invalid
    check_transform(B, "T")
    B = T.copy()
    B[2, 2] = -1.0
    assert "reflection" in message(B)
    assert "4x4" in message(np.eye(3))
    assert "4x4" in message("no")


def _bits(q):
    """The floats of `q` exactly (float.hex tells -0.0 from 0.0), or None."""
    return None if q is None else [float(v).hex() for v in q]


@pytest.mark.parametrize("name", CLOSED_FORM_SHIPPED)
def test_the_generated_search_is_straight_line_code_of_literals(name):
    """The generated source reads no attribute of the solver and calls no fit: the arm's and
    the limits' constants are literals in it, the fits inline (the point of generating it)."""
    robot = Robot.load(name)
    cf = robot.solver.closed_form
    body, namespace = cf.nearest_source(robot.solver._limits)
    assert "self" not in body and "_fit(" not in body
    for value in (*cf._s[:15], robot.solver._limits[0][4]):  # pose constants, a weight
        assert value == 0.0 or repr(abs(value)) in body
    compile("def f():\n" + body, "<body>", "exec")  # a function body of its own
    assert callable(namespace["_fit_outside"])


@pytest.mark.parametrize("name", CLOSED_FORM_SHIPPED)
def test_the_fast_path_is_the_general_path(name):
    """ClosedFormSolver.try_solve (Robot.ik's generated fast path: checks, search, FK) gives
    the general path's answer bit for bit, or None, and Robot.ik the same answer either way:
    random, singular and unreachable poses, near and far seeds."""
    robot = Robot.load(name)
    solver = robot.solver
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 13)
    lo = np.maximum(robot.lower_limits, -2 * np.pi)
    hi = np.minimum(robot.upper_limits, 2 * np.pi)
    Q = rng.uniform(lo, hi, size=(300, 6))
    poses = [robot.fk(q) for q in Q] + _singular_poses(robot, rng, 80)
    far = robot.fk(Q[0])
    far[:3, 3] *= 10.0
    poses.append(far)
    decided = 0
    for k, T in enumerate(poses):
        q_true = Q[k % len(Q)]
        d = (1e-3, 2e-3, 0.05, 3.0)[k % 4]
        seed = np.clip(q_true + rng.uniform(-d, d, 6), robot.lower_limits, robot.upper_limits)
        fast = solver.try_solve(T, seed)
        general = solver.solve_floats(T, T.ravel().tolist(), seed, seed.tolist())
        if fast is None:
            continue
        decided += 1
        assert general is not None and _bits(fast) == _bits(general), k
        assert np.abs(robot.fk(fast) - T).max() <= 1e-6 and robot.within_limits(fast)
        assert _bits(robot.ik(T, seed)) == _bits(fast)
        assert _bits(robot.ik(T.tolist(), seed.tolist())) == _bits(fast)  # the general path
    assert decided >= 300
    assert solver.try_solve(far, robot.home) is None


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # check_q's 1e200
def test_the_fast_path_leaves_every_refusal_to_the_checks():
    """Whatever try_solve does not accept it leaves to Robot.ik's checks, which raise their
    messages; a numeric solver decides nothing there."""
    from pendant import InvalidInputError, UnreachableError

    robot = Robot.load("ur5")
    solver = robot.solver
    q0 = robot.home + 0.2
    T = robot.fk(q0)
    assert solver.try_solve(T, q0) is not None

    def refused(T_bad, seed, message):
        assert solver.try_solve(T_bad, seed) is None
        with pytest.raises(InvalidInputError) as info:
            robot.ik(T_bad, seed)
        assert message in str(info.value)

    for idx, bad in [((0, 3), np.nan), ((2, 3), np.inf), ((1, 1), np.nan), ((0, 2), -np.inf)]:
        B = T.copy()
        B[idx] = bad
        refused(B, q0, "values must be finite")
    B = T.copy()
    B[3] = [0.0, 0.0, 0.0, 2.0]
    refused(B, q0, "last row")
    B = T.copy()
    B[0, 0] += 2e-6
    refused(B, q0, "not a rotation matrix")
    B = T.copy()
    B[:3, 0] *= -1.0
    refused(B, q0, "reflection")
    refused(np.eye(3), q0, "4x4")
    for seed in (np.full(6, np.nan), np.array([1e200] * 6), q0 + [np.inf, 0, 0, 0, 0, 0]):
        refused(T, seed, "finite")
    refused(T, q0[:5], "expected shape (6,)")
    # other types go the general way and give the same answer
    assert solver.try_solve(T.astype(np.float32), q0) is None
    assert solver.try_solve(T, q0.tolist()) is None
    assert robot.ik(T.tolist(), q0.tolist()).tolist() == robot.ik(T, q0).tolist()
    assert robot.ik(T).tolist() == robot.ik(T, robot.home).tolist()
    far = T.copy()
    far[:3, 3] = [1e200, 0.0, 0.0]
    assert solver.try_solve(far, q0) is None
    with pytest.raises(UnreachableError):
        robot.ik(far, q0)
    panda = Robot.load("panda")  # its own fast path: tests/test_redundant_ik.py
    T7 = panda.fk(panda.home)
    assert panda.solver.try_solve(T7, panda.home).tolist() == panda.ik(T7.tolist()).tolist()
