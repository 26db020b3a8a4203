"""The closed-form arms loaded without Pinocchio (:mod:`pendant.kinematics.serial`) against
the same robot loaded on Pinocchio, on every shipped robot: the same joints, limits, frames
and closed form, FK and Jacobians within 1e-12, the same IK answers; and the Pinocchio model
built on first use of what needs it, the same as the eager one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pendant.kinematics import Robot, Tool
from pendant.kinematics.catalog import resolve_robot
from pendant.kinematics.chain import Chain
from pendant.kinematics.ik import recognise
from pendant.kinematics.loading import load_definition
from pendant.kinematics.serial import SerialChain, serial_model
from pendant.kinematics.urdf import read_urdf
from pendant.transforms import transform_from_xyz_abc

ROBOTS = sorted(
    p.parent.name for p in (Path(__file__).resolve().parents[1] / "robots").glob("*/robot.toml")
)
CLOSED_FORM = ("irb120", "kr6_r900", "ur10", "ur3", "ur5")


def _eager(name: str, tool: Tool | None = None) -> Robot:
    """The robot on Pinocchio, as every robot was loaded before."""
    d = load_definition(name)
    d = type(d)(**{**d.__dict__, "serial": None, "views": {}})
    d.model  # noqa: B018  built now
    return Robot(d, tool or d.default_tool)


def _q(robot, n, seed):
    rng = np.random.default_rng(seed)
    lo = np.maximum(robot.lower_limits, -np.pi)
    hi = np.minimum(robot.upper_limits, np.pi)
    return rng.uniform(lo, hi, size=(n, robot.dof))


def test_the_closed_form_arms_load_without_pinocchio_and_the_others_do_not():
    for name in ROBOTS:
        robot = Robot.load(name)
        lazy = isinstance(robot._chain, SerialChain)
        assert lazy == (name in CLOSED_FORM), name
    assert set(CLOSED_FORM) <= set(ROBOTS)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_urdf_chain_has_pinocchios_frames_joints_and_limits(name):
    serial = serial_model(read_urdf(resolve_robot(name).urdf_path))
    eager = _eager(name)
    if serial is None:
        assert name not in CLOSED_FORM
        return
    model = eager.model
    assert serial.frame_names == tuple(f.name for f in model.frames)
    if eager.locked_joints:
        return
    assert serial.joint_names == eager.joint_names
    assert np.array_equal(serial.lower, model.lowerPositionLimit)
    assert np.array_equal(serial.upper, model.upperPositionLimit)
    assert np.array_equal(serial.velocity, model.velocityLimit)
    for f in model.frames:
        if f.name != "universe":
            assert serial.parent_joint(f.name) == model.frames[model.getFrameId(f.name)].parentJoint


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_a_closed_form_arm_is_the_same_robot_either_way(name):
    lazy, eager = Robot.load(name), _eager(name)
    assert isinstance(lazy._chain, SerialChain) and isinstance(eager._chain, Chain)
    assert lazy.joint_names == eager.joint_names
    for a in ("lower_limits", "upper_limits", "velocity_limits", "acceleration_limits", "home"):
        assert np.array_equal(getattr(lazy, a), getattr(eager, a)), a
    assert lazy.frame_names == eager.frame_names
    assert lazy.task_rows == eager.task_rows == (0, 1, 2, 3, 4, 5)
    assert lazy.closed_form_family == eager.closed_form_family
    assert lazy._definition.industrial_6r == eager._definition.industrial_6r
    assert lazy.reach_bound == pytest.approx(eager.reach_bound, rel=1e-15)
    assert lazy.curvature_bound == pytest.approx(eager.curvature_bound, rel=1e-15)
    assert lazy.controller == eager.controller
    a, b = lazy.solver.closed_form, eager.solver.closed_form
    assert a.frame_id == b.frame_id
    assert np.allclose(a.q_home, b.q_home, atol=1e-12) and np.array_equal(a.q_sign, b.q_sign)
    assert np.allclose(a.base_rotation, b.base_rotation, atol=1e-12)


@pytest.mark.parametrize("name", CLOSED_FORM)
@pytest.mark.parametrize("offset", [None, (10, -20, 150, 30, 10, -40)])
def test_fk_jacobians_frames_and_axes_equal_pinocchios(name, offset):
    tool = None
    if offset is not None:
        x, y, z, a, b, c = offset
        T = transform_from_xyz_abc(x / 1e3, y / 1e3, z / 1e3, *np.radians([a, b, c]))
        tool = Tool("tool0", T)
    lazy = Robot.load(name).with_tool(tool)
    eager = _eager(name, tool)
    Q = _q(lazy, 40, 3)
    for q in Q:
        assert np.abs(lazy.fk(q) - eager.fk(q)).max() <= 1e-12
        assert np.abs(lazy.jacobian(q) - eager.jacobian(q)).max() <= 1e-12
        for frame in lazy.frame_names:
            assert np.abs(lazy.frame_pose(q, frame) - eager.frame_pose(q, frame)).max() <= 1e-12
        for x, y in zip(lazy.joint_axes(q), eager.joint_axes(q), strict=True):
            assert np.abs(x - y).max() <= 1e-12
        s, t = lazy.singularity(q), eager.singularity(q)
        assert s.kind == t.kind and s.sigma_min == pytest.approx(t.sigma_min, abs=1e-12)
        assert (
            np.abs(
                lazy.inverse_velocity(q, np.ones(6)) - eager.inverse_velocity(q, np.ones(6))
            ).max()
            <= 1e-9
        )
    for a, b in zip(lazy.sample(Q[:1]), eager.sample(Q[:1]), strict=True):
        assert np.abs(a - b).max() <= 1e-12
    assert np.abs(lazy.fk_positions(Q[:1]) - eager.fk_positions(Q[:1])).max() <= 1e-12
    # the URDF's own chain of transforms, which verifies the closed form, is exact too
    T, J = lazy._chain.reference(Q)
    for k, q in enumerate(Q):
        assert np.abs(T[k] - eager.fk(q)).max() <= 1e-12
        assert np.abs(J[k] - eager.jacobian(q)).max() <= 1e-12


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_ik_answers_are_the_same(name):
    lazy, eager = Robot.load(name), _eager(name)
    Q = _q(lazy, 60, 5)
    rng = np.random.default_rng(6)
    for q in Q:
        T = eager.fk(q)
        seed = lazy.clip(q + rng.uniform(-0.05, 0.05, lazy.dof))
        # the same branch; the numbers to rounding (the screws are the URDF's arithmetic)
        assert np.abs(lazy.ik(T, seed) - eager.ik(T, seed)).max() <= 1e-12
        a, b = lazy.ik_solutions(T), eager.ik_solutions(T)
        assert len(a) == len(b)
        assert all(np.abs(x - y).max() <= 1e-12 for x, y in zip(a, b, strict=True))
    T_path = np.array([eager.fk(q) for q in np.linspace(Q[0], Q[0] + 0.05, 20)])
    a, b = lazy.ik_path(T_path, Q[0]), eager.ik_path(T_path, Q[0])
    assert a.q.shape == b.q.shape and np.abs(a.q - b.q).max() <= 1e-12
    assert a.failed_at == b.failed_at


def test_the_pinocchio_model_is_built_on_first_use_and_is_the_eager_one():
    robot = Robot.load("ur5").with_tcp("tool0", tool=transform_from_xyz_abc(0, 0, 0.1))
    chain = robot._chain
    assert chain._pin is None and callable(robot._definition.built_model)
    model = robot.model  # collision geometry is built on this
    eager = _eager("ur5")
    assert model.nq == eager.model.nq and [f.name for f in model.frames] == list(robot.frame_names)
    assert chain.model.frames[chain.frame_id].name == "pendant_tcp"
    # Newton (an unreachable target's best attempt) runs on it
    far = transform_from_xyz_abc(0.0, 0.0, 1.15)  # within the reach bound, out of reach
    with pytest.raises(Exception, match="no joint solution"):
        robot.ik(far)
    q = robot.home
    assert np.abs(chain.pinocchio().fk(q) - robot.fk(q)).max() <= 1e-12


def test_recognition_from_the_pinocchio_model_is_the_same_closed_form():
    robot = Robot.load("irb120")
    eager = _eager("irb120")
    cf = recognise(eager._chain.model, eager._chain.frame_id)
    Q = _q(robot, 20, 9)
    T = np.array([eager.fk(q) for q in Q])
    assert np.array_equal(
        np.isnan(cf.solutions_batch(T)), np.isnan(robot.solver.closed_form.solutions_batch(T))
    )


def test_a_six_axis_arm_without_a_closed_form_solves_by_newton_on_demand(tmp_path):
    """A serial 6R arm whose wrist is not spherical (joint 5 offset sideways): loaded without
    Pinocchio all the same, numeric IK (the Pinocchio chain built then), the same answers as
    on Pinocchio."""
    text = (Path(__file__).resolve().parents[1] / "robots/irb120/irb120.urdf").read_text()
    text = text.replace(
        '<origin xyz="0.302 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>',
        ('<origin xyz="0.302 0.02 0.01" rpy="0.1 0 0"/><axis xyz="0 1 0"/>'),
    )
    urdf = tmp_path / "bent.urdf"
    urdf.write_text(text)
    lazy = Robot.load(urdf, tcp_frame="tool0")
    assert isinstance(lazy._chain, SerialChain) and lazy.closed_form_family is None
    assert lazy._chain._pin is None
    d = load_definition(urdf, tcp_frame="tool0")
    d = type(d)(**{**d.__dict__, "serial": None, "views": {}})
    eager = Robot(d, d.default_tool)
    assert eager.closed_form_family is None and isinstance(eager._chain, Chain)
    for q in _q(lazy, 10, 11):
        assert np.abs(lazy.fk(q) - eager.fk(q)).max() <= 1e-12
        assert np.abs(lazy.jacobian(q) - eager.jacobian(q)).max() <= 1e-12
    q = lazy.clip(np.array([0.2, 0.3, -0.2, 0.4, 0.8, -0.3]))
    T = lazy.fk(q)
    seed = q + 0.02
    a, b = lazy.ik(T, seed), eager.ik(T, seed)
    assert np.abs(a - b).max() <= 1e-9
    assert lazy._chain._pin is not None  # Newton ran on Pinocchio


@pytest.mark.parametrize("name", ["ur5", "kr6_r900"])
def test_recognition_from_screws_is_refused_when_the_reference_disagrees(name):
    """The closed form recognised without Pinocchio is verified against the URDF's chain of
    transforms: a reference 2 um off (or one Jacobian off, making a sample look regular
    when it is not the branch's) refuses it."""
    from pendant.kinematics.ik import recognise_screws

    chain = Robot.load(name)._chain
    serial = chain.serial

    def recognised(reference):
        return recognise_screws(serial.axes0, serial.points0, chain.M0, reference, chain.frame_id)

    assert recognised(chain.reference) is not None

    def shifted(Q):
        T, J = chain.reference(Q)
        T[:, 0, 3] += 2e-6
        return T, J

    assert recognised(shifted) is None
    other = Robot.load(name).with_tcp("tool0", tool=transform_from_xyz_abc(0, 0, 0.01))._chain
    assert recognised(other.reference) is None


def test_single_pose_verification_without_pinocchio_then_with_it(monkeypatch):
    """Without Pinocchio in the process a single-pose IK answer is verified by the product of
    exponentials (the same 16 numbers to rounding), and after _RENT verifications by the
    Pinocchio chain, built then; with Pinocchio in the process, by it at once."""
    import types

    from pendant.kinematics import serial as serial_module

    robot = Robot.load("ur5").with_tcp("tool0", tool=transform_from_xyz_abc(0, 0, 0.02))
    chain = robot._chain
    eager = _eager("ur5", robot.tool)
    q = _q(robot, 1, 4)[0]
    # as in a process without Pinocchio (the module itself cannot be imported twice)
    monkeypatch.setattr(serial_module, "sys", types.SimpleNamespace(modules={}))
    monkeypatch.setattr(serial_module, "_RENT", 3)
    for _ in range(3):
        h = chain.pose_list(q)
        assert chain._pin is None
        assert np.abs(np.array(h) - eager.fk(q).ravel()).max() <= 1e-12
    T = eager.fk(q)
    assert np.abs(robot.ik(T, q + 0.01) - q).max() <= 1e-9  # the fourth: Pinocchio's
    assert chain._pin is not None
    assert np.abs(np.array(chain.pose_list(q)) - T.ravel()).max() <= 1e-12
