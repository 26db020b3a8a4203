"""Malformed and hostile URDFs: a clear RobotLoadError naming the file, quickly, never a hang
or a crash inside Pinocchio."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from pendant import Robot, RobotLoadError
from pendant.kinematics.urdf import MAX_URDF_BYTES

GOOD_JOINT = (
    "<link name='base'/><link name='l1'>{visual}</link>"
    "<joint name='j1' type='revolute'><parent link='base'/><child link='l1'/>"
    "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1'/></joint>"
)


def write(tmp_path: Path, text: str, name: str = "arm.urdf") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def load_quickly(p: Path):
    t0 = time.perf_counter()
    try:
        return Robot.load(p)
    finally:
        assert time.perf_counter() - t0 < 5.0, "loading must not hang"


def test_missing_mesh_is_a_clear_error_when_the_robot_is_drawn(tmp_path):
    visual = "<visual><geometry><mesh filename='package://nowhere_pkg/meshes/l1.stl'/></geometry></visual>"
    p = write(tmp_path, f"<robot name='r'>{GOOD_JOINT.format(visual=visual)}</robot>")
    robot = load_quickly(p)  # the kinematics do not need meshes
    with pytest.raises(RobotLoadError) as info:
        robot.check_meshes()
    msg = str(info.value)
    assert str(p) in msg and "package://nowhere_pkg/meshes/l1.stl" in msg
    assert "PENDANT_PACKAGE_PATH" in msg


def test_shipped_robots_have_all_their_meshes():
    for name in ("ur5", "irb120", "panda", "rr_planar"):
        Robot.load(name).check_meshes()


@pytest.mark.parametrize(
    "limit, expected",
    [
        ("<limit lower='2' upper='-2' velocity='1'/>", "inverted"),
        ("<limit lower='-2' upper='2'/>", "velocity"),
        ("<limit lower='-2' upper='2' velocity='-3'/>", "positive"),
        ("<limit lower='nan' upper='2' velocity='1'/>", "not finite"),
        ("", "has no <limit>"),
    ],
)
def test_inverted_or_missing_limits(tmp_path, limit, expected):
    body = GOOD_JOINT.format(visual="").replace("<limit lower='-1' upper='1' velocity='1'/>", limit)
    p = write(tmp_path, f"<robot name='r'>{body}</robot>")
    with pytest.raises(RobotLoadError, match=expected) as info:
        load_quickly(p)
    assert str(p) in str(info.value) and "j1" in str(info.value)


def test_kinematic_loop(tmp_path):
    body = GOOD_JOINT.format(visual="") + (
        "<joint name='back' type='fixed'><parent link='l1'/><child link='base'/></joint>"
    )
    p = write(tmp_path, f"<robot name='r'>{body}</robot>")
    with pytest.raises(RobotLoadError, match="loop|root"):
        load_quickly(p)


def test_very_large_file_is_refused_without_reading_it(tmp_path):
    p = tmp_path / "huge.urdf"
    with open(p, "wb") as f:
        f.write(b"<robot name='r'>")
        f.seek(MAX_URDF_BYTES + 10)
        f.write(b"</robot>")
    with pytest.raises(RobotLoadError, match="more than"):
        load_quickly(p)


@pytest.mark.parametrize(
    "doc",
    [
        # external entity: would read a local file into the model
        "<?xml version='1.0'?><!DOCTYPE r [<!ENTITY x SYSTEM 'file:///etc/passwd'>]>"
        "<robot name='&x;'><link name='a'/></robot>",
        # billion laughs: exponential entity expansion
        "<?xml version='1.0'?><!DOCTYPE r [<!ENTITY a 'aaaaaaaaaa'>"
        + "".join(
            f"<!ENTITY {c} '{('&' + p + ';') * 10}'>"
            for p, c in zip("abcdefg", "bcdefgh", strict=True)
        )
        + "]><robot name='&h;'><link name='a'/></robot>",
    ],
)
def test_entities_are_refused(tmp_path, doc):
    p = write(tmp_path, doc)
    with pytest.raises(RobotLoadError, match="DOCTYPE|ENTITY"):
        load_quickly(p)


@pytest.mark.parametrize(
    "content, expected",
    [
        (b"\x00\x01\x02garbage\xff", "not well-formed"),
        (b"", "not well-formed"),
        (b"<robot name='r'></robot>", "at least one"),
        (b"<notarobot/>", "expected <robot>"),
        (b"<robot name='r'>" + b"<a>" * 50000 + b"</a>" * 50000 + b"</robot>", "at least one"),
    ],
)
def test_garbage_and_deep_nesting(tmp_path, content, expected):
    p = tmp_path / "bad.urdf"
    p.write_bytes(content)
    with pytest.raises(RobotLoadError, match=expected):
        load_quickly(p)


def test_many_joints_load_in_bounded_time(tmp_path):
    links = ["<link name='l0'/>"]
    joints = []
    for i in range(1, 61):
        links.append(f"<link name='l{i}'/>")
        joints.append(
            f"<joint name='j{i}' type='revolute'><parent link='l{i - 1}'/><child link='l{i}'/>"
            f"<origin xyz='0 0 0.01'/><axis xyz='0 1 0'/>"
            "<limit lower='-1' upper='1' velocity='1'/></joint>"
        )
    p = write(tmp_path, "<robot name='snake'>" + "".join(links + joints) + "</robot>")
    robot = load_quickly(p)
    assert robot.dof == 60


def test_a_directory_is_not_a_urdf(tmp_path):
    d = tmp_path / "x.urdf"
    d.mkdir()
    with pytest.raises(RobotLoadError):
        load_quickly(d)
