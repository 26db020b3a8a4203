"""Loading robots: names, packaged robots, user URDFs, and every bad input as a clear error."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendant
from pendant import (
    InvalidInputError,
    PendantError,
    Robot,
    RobotLoadError,
    UnknownFrameError,
    available_robots,
)

RR_URDF = Path(__file__).resolve().parent.parent / "robots" / "rr_planar" / "rr_planar.urdf"


def test_public_api_is_reexported():
    for name in ("Robot", "Singularity", "PendantError", "UnreachableError", "available_robots"):
        assert hasattr(pendant, name)


def test_shipped_robots_are_available():
    names = available_robots()
    for name in ("rr_planar", "rtt_cylindrical", "irb120", "ur3", "ur5", "ur10", "panda"):
        assert name in names


def test_ur5_has_its_six_urdf_joints_and_limits():
    robot = Robot.load("ur5")
    assert robot.joint_names == (
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    )
    assert robot.dof == 6
    assert robot.tcp_frame == "tool0"
    np.testing.assert_allclose(robot.velocity_limits, [3.15, 3.15, 3.15, 3.2, 3.2, 3.2])
    assert robot.upper_limits[2] == pytest.approx(math.pi)
    assert np.all(robot.acceleration_limits > 0)
    with pytest.raises(ValueError):
        robot.lower_limits[0] = 0.0  # read-only


def test_ur5_meshes_resolve_to_real_files():
    robot = Robot.load("ur5")
    paths = robot.mesh_paths()
    assert paths and all(p.is_file() for p in paths)


def test_panda_fingers_are_locked():
    robot = Robot.load("panda")
    assert robot.dof == 7
    assert not any("finger" in n for n in robot.joint_names)


def test_unknown_robot_lists_the_available_names():
    with pytest.raises(RobotLoadError) as info:
        Robot.load("ur55")
    assert "ur55" in str(info.value)
    assert "ur5" in info.value.available and "irb120" in str(info.value)


def test_load_a_user_urdf_by_path():
    robot = Robot.load(str(RR_URDF))
    assert robot.dof == 2
    assert robot.name == "rr_planar"


def _write(tmp_path: Path, body: str, name="arm.urdf") -> Path:
    p = tmp_path / name
    p.write_text(f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n')
    return p


ONE_JOINT = """
<link name="base"/><link name="l1"/>
<joint name="j1" type="{type}"><parent link="base"/><child link="l1"/>
  <axis xyz="0 0 1"/>{limit}</joint>
"""


def test_continuous_joints_become_plus_minus_360_degrees(tmp_path):
    p = _write(
        tmp_path, ONE_JOINT.format(type="continuous", limit='<limit velocity="2" effort="1"/>')
    )
    robot = Robot.load(p)
    assert robot.lower_limits[0] == pytest.approx(-2 * math.pi)
    assert robot.upper_limits[0] == pytest.approx(2 * math.pi)


@pytest.mark.parametrize(
    "body, expected",
    [
        ("<link name='a'", "not well-formed XML"),
        (ONE_JOINT.format(type="revolute", limit=""), "has no <limit>"),
        (
            ONE_JOINT.format(type="revolute", limit='<limit lower="1" upper="-1" velocity="1"/>'),
            "inverted",
        ),
        (ONE_JOINT.format(type="revolute", limit='<limit lower="-1" upper="1"/>'), "velocity"),
        (
            ONE_JOINT.format(type="revolute", limit='<limit lower="-1" upper="x" velocity="1"/>'),
            "not a number",
        ),
        (ONE_JOINT.format(type="hinge", limit=""), "type 'hinge'"),
        (
            "<link name='base'/><link name='a'/><link name='b'/>"
            "<joint name='j1' type='fixed'><parent link='base'/><child link='a'/></joint>"
            "<joint name='j2' type='revolute'><parent link='a'/><child link='b'/>"
            "<limit lower='-1' upper='1' velocity='1'/></joint>"
            "<joint name='j3' type='fixed'><parent link='b'/><child link='a'/></joint>",
            "kinematic loop",
        ),
        ("<link name='base'/>", "no moving joints"),
    ],
)
def test_malformed_urdf_names_the_file_and_the_problem(tmp_path, body, expected):
    p = _write(tmp_path, body)
    with pytest.raises(RobotLoadError) as info:
        Robot.load(p)
    assert str(p) in str(info.value)
    assert expected in str(info.value)


def test_urdf_with_external_entity_is_refused(tmp_path):
    p = tmp_path / "evil.urdf"
    p.write_text(
        '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
        '<robot name="r"><link name="a">&x;</link></robot>'
    )
    with pytest.raises(RobotLoadError, match="ENTITY"):
        Robot.load(p)


def test_missing_urdf_file():
    with pytest.raises(RobotLoadError, match="does not exist"):
        Robot.load("/nonexistent/arm.urdf")


def test_package_uris_resolve_relative_to_the_urdf(tmp_path):
    pkg = tmp_path / "my_arm_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "l1.stl").write_text("solid x\nendsolid x\n")
    body = ONE_JOINT.format(type="revolute", limit='<limit lower="-1" upper="1" velocity="1"/>')
    body = body.replace(
        '<link name="l1"/>',
        '<link name="l1"><visual><geometry>'
        '<mesh filename="package://my_arm_description/meshes/l1.stl"/></geometry></visual></link>',
    )
    p = _write(pkg / "urdf", body)
    robot = Robot.load(p)
    assert robot.mesh_paths() == [pkg / "meshes" / "l1.stl"]


# ---------------------------------------------------------------- bad arguments
@pytest.mark.parametrize(
    "q",
    [
        [0.0] * 5,
        [0.0] * 7,
        [[0.0] * 6],
        [0, 0, float("nan"), 0, 0, 0],
        [0, 0, float("inf"), 0, 0, 0],
        "abc",
        None,
    ],
)
def test_bad_joint_vectors_are_clear_errors(ur5, q):
    for call in (ur5.fk, ur5.jacobian, ur5.singularity):
        with pytest.raises(InvalidInputError) as info:
            call(q)
        assert "q" in str(info.value)
    if q is not None:  # seed=None means "from home"
        with pytest.raises(InvalidInputError):
            ur5.ik(ur5.fk(ur5.home), q)
    with pytest.raises(InvalidInputError):
        ur5.inverse_velocity(q, np.zeros(6))


@pytest.mark.parametrize(
    "T", [np.eye(3), np.full((4, 4), np.nan), np.diag([1.0, 1.0, -1.0, 1.0]), np.ones((4, 4)), "x"]
)
def test_bad_targets_are_clear_errors(ur5, T):
    with pytest.raises(InvalidInputError):
        ur5.ik(T, ur5.home)


def test_bad_twist_is_a_clear_error(ur5):
    with pytest.raises(InvalidInputError, match="vx"):
        ur5.inverse_velocity(ur5.home, [1.0, 2.0])
    with pytest.raises(InvalidInputError, match="dt"):
        ur5.rmrc_step(ur5.home, ur5.fk(ur5.home), dt=0.0)


def test_unknown_frame_lists_the_frames():
    with pytest.raises(UnknownFrameError) as info:
        Robot.load("ur5", tcp_frame="flange9")
    assert "tool0" in str(info.value)
    assert isinstance(info.value, PendantError)
    with pytest.raises(UnknownFrameError):
        Robot.load("ur5").frame_pose(np.zeros(6), "nope")


def test_cli_help_works():
    for cmd in ([sys.executable, "-m", "pendant", "--help"], ["pendant", "--help"]):
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=60, check=False)
        assert out.returncode == 0
        for sub in ("serve", "run", "check"):
            assert sub in out.stdout


def test_cli_lists_robots():
    out = subprocess.run(
        [sys.executable, "-m", "pendant", "robots"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert out.returncode == 0 and "ur5" in out.stdout and "irb120" in out.stdout
