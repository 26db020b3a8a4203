"""Tree-shaped robots (two arms on a torso, an arm on a legged base, humanoids) load as one
chain: the joints from the root to the TCP frame move, every other joint is held fixed, and
which chain was chosen is said. `--tcp FRAME` and a program's `TOOL FRAME` choose another
chain; a frame that does not exist is an 'unknown-frame' finding, never a traceback. Also:
1- and 2-joint arms, floating bases, and zero velocity limits (refused with what to do, fixed
by a robot.toml's [velocity_limits]).

The robots are example-robot-data's; only their URDFs are read (no mesh is loaded)."""

from __future__ import annotations

import csv
import json
import math
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from pendant import Robot, cli
from pendant.check import check_program, load_robot
from pendant.errors import RobotLoadError, UnknownFrameError
from pendant.language import parse_program

ERD = Path(str(metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share"))) / (
    "example-robot-data/robots"
)

TIAGO_DUAL = ERD / "tiago_description/robots/tiago_dual.urdf"
BAXTER = ERD / "baxter_description/urdf/baxter.urdf"
TALOS = ERD / "talos_data/robots/talos_full_v2.urdf"
ROMEO = ERD / "romeo_description/urdf/romeo.urdf"
B1_Z1 = ERD / "b1_description/urdf/b1-z1.urdf"
ANYMAL_KINOVA = ERD / "anymal_b_simple_description/robots/anymal-kinova.urdf"
PR2 = ERD / "pr2_description/urdf/pr2.urdf"

# urdf, TCP frame chosen by default, its chain's joints (first, last, how many)
DEFAULT_CHAINS = [
    (TIAGO_DUAL, "hand_left_grasping_frame", "torso_lift_joint", "arm_left_7_joint", 8),
    (BAXTER, "left_gripper", "left_s0", "left_w2", 7),
    (TALOS, "wrist_left_ft_tool_link", "torso_1_joint", "arm_left_7_joint", 9),
    (ROMEO, "l_gripper", "TrunkYaw", "LWristPitch", 8),
    (B1_Z1, "gripperStator", "joint1", "joint6", 6),
    (ANYMAL_KINOVA, "j2s6s200_end_effector", "j2s6s200_joint_1", "j2s6s200_joint_6", 6),
    (PR2, "l_gripper_tool_frame", "torso_lift_joint", "l_wrist_roll_joint", 8),
]


@pytest.fixture(scope="module")
def baxter() -> Robot:
    return Robot.load(BAXTER)


def check(capsys, *args):
    status = cli.main(["check", *map(str, args)])
    return status, capsys.readouterr().out


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ---------------------------------------------------------------- the default chain
@pytest.mark.parametrize(
    "urdf, frame, first, last, dof", DEFAULT_CHAINS, ids=[c[0].stem for c in DEFAULT_CHAINS]
)
def test_a_tree_loads_as_the_chain_to_its_longest_arm(urdf, frame, first, last, dof):
    robot = Robot.load(urdf)
    assert robot.tcp_frame == frame
    assert robot.dof == dof
    assert robot.joint_names[0] == first and robot.joint_names[-1] == last
    (note,) = robot.notes
    assert note.startswith("tree-shaped robot: using the chain ")
    assert f"{frame} ({dof} joints)" in note and "--tcp FRAME or TOOL FRAME" in note
    # what crashed with "IndexError: index 0 is out of bounds": the singularity measure
    s = robot.singularity(robot.home)
    assert math.isfinite(s.sigma_min) and len(s.singular_values) == len(robot.task_rows) > 0
    # every joint off the chain is held fixed, within its limits
    assert not set(robot.locked_joints) & set(robot.joint_names)
    assert robot.frame_pose(robot.home, frame) == pytest.approx(robot.fk(robot.home))


def test_the_other_arm_stays_where_it_is_held(baxter):
    rng = np.random.default_rng(3)
    poses = [baxter.frame_pose(baxter.clip(rng.uniform(-2, 2, 7)), "right_gripper") for _ in "ab"]
    np.testing.assert_allclose(poses[0], poses[1], atol=1e-12)
    assert {"right_s0", "right_w2", "head_pan"} <= set(baxter.locked_joints)


def test_a_serial_robot_is_not_reduced(ur5):
    assert ur5.notes == () and ur5.chain_frames is None and ur5.dof == 6
    assert ur5.with_tcp("wrist_2_link").dof == 6  # a frame part-way up the arm, as before


def test_tool0_is_preferred_on_a_tree(tmp_path):
    text = BAXTER.read_text().replace(
        "</robot>",
        '<link name="tool0"/><joint name="tool0_joint" type="fixed">'
        '<parent link="right_hand_link"/><child link="tool0"/></joint></robot>',
    )
    robot = Robot.load(write(tmp_path, "baxter_tool0.urdf", text))
    assert robot.tcp_frame == "tool0" and robot.joint_names[0] == "right_s0"


# ---------------------------------------------------------------- choosing another chain
def test_tcp_frame_chooses_the_other_arm(baxter):
    right = Robot.load(BAXTER, tcp_frame="right_gripper")
    assert right.tcp_frame == "right_gripper"
    assert right.joint_names == tuple(
        f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    )
    assert "left_s0" in right.locked_joints
    assert baxter.joint_names[0] == "left_s0"  # the first robot is unchanged


def test_with_tool_refuses_a_frame_on_another_branch_and_with_chain_to_loads_it(baxter):
    with pytest.raises(UnknownFrameError) as info:
        baxter.with_tcp("right_gripper")
    message = str(info.value)
    assert "another branch" in message and "right_gripper" in message and "left_w2" in message
    assert baxter.with_tcp("left_hand_link").dof == 7  # a frame of the chain is a TCP as before
    right = baxter.with_chain_to("right_gripper")
    assert right.tcp_frame == "right_gripper" and right.joint_names[0] == "right_s0"
    assert baxter.with_chain_to("left_hand_link") is baxter
    assert baxter.with_chain_to("nowhere") is baxter
    with pytest.raises(UnknownFrameError):
        Robot.load(BAXTER, tcp_frame="nowhere")


def test_a_frame_no_joint_moves_is_not_a_tcp(baxter):
    with pytest.raises(UnknownFrameError, match="not moved by any"):
        baxter.with_tcp("base")


def test_load_robot_takes_the_chain_of_the_programs_tool():
    program = parse_program("TOOL right_gripper\nWAIT 1s\n")
    assert load_robot(str(BAXTER), program).joint_names[0] == "right_s0"
    assert load_robot(str(BAXTER), program, tcp_frame="left_gripper").joint_names[0] == "left_s0"
    assert load_robot(str(BAXTER), None).joint_names[0] == "left_s0"


# ---------------------------------------------------------------- pendant check and run
WAIT_ONLY = "WAIT 0.5s\n"
SHORT_PTP = {
    BAXTER: "PTP J(10, -20, 10, 30, 10, 10, 10) v=50%\nWAIT 0.2s\n",
    TALOS: "PTP J(5, 5, 10, 20, 10, -30, 10, 0, 10) v=50%\n",
    B1_Z1: "PTP J(10, 30, -30, 10, 10, 10) v=50%\n",
}


@pytest.mark.parametrize("urdf", [BAXTER, TALOS, B1_Z1], ids=lambda p: p.stem)
def test_check_a_wait_and_a_ptp_on_a_tree(capsys, tmp_path, urdf):
    for text in (WAIT_ONLY, SHORT_PTP[urdf]):
        p = write(tmp_path, "p.pnd", f"ROBOT {urdf}\n{text}")
        status, out = check(capsys, p)
        assert status == 0, out
        assert f"{p}: note: tree-shaped robot: using the chain " in out
        assert f"{p}: ok:" in out and "Traceback" not in out


def test_check_tcp_chooses_the_other_arm(capsys, tmp_path):
    p = write(tmp_path, "p.pnd", SHORT_PTP[BAXTER])
    status, out = check(capsys, p, "--robot", BAXTER, "--tcp", "right_gripper", "--format", "json")
    assert status == 0, out
    (report,) = json.loads(out)["programs"]
    assert report["ok"] and "right_w2 → right_gripper (7 joints)" in report["notes"][0]


def test_check_tool_on_the_other_arm(capsys, tmp_path):
    p = write(tmp_path, "p.pnd", "TOOL right_gripper X(0, 0, 50, 0, 0, 0)\n" + SHORT_PTP[BAXTER])
    status, out = check(capsys, p, "--robot", BAXTER)
    assert status == 0, out
    assert "right_w2 → right_gripper (7 joints)" in out


def test_tool_on_another_branch_than_tcp_is_an_unknown_frame(capsys, tmp_path):
    p = write(tmp_path, "p.pnd", "TOOL right_gripper\n" + WAIT_ONLY)
    status, out = check(capsys, p, "--robot", BAXTER, "--tcp", "left_gripper")
    assert status == 1
    assert f"{p}:1:6: error: unknown-frame: TOOL right_gripper: frame 'right_gripper' is on " in out
    assert "another branch" in out


def test_an_unknown_frame_is_a_finding(capsys, tmp_path):
    p = write(tmp_path, "p.pnd", "TOOL nowhere\n" + WAIT_ONLY)
    status, out = check(capsys, p, "--robot", TIAGO_DUAL)
    assert status == 1
    assert f"{p}:1:6: error: unknown-frame: TOOL nowhere: the robot has no such frame" in out
    assert "more" in out and len(out) < 4000  # the frames listed, not all 600 of them
    p = write(tmp_path, "q.pnd", WAIT_ONLY)
    status, out = check(capsys, p, "--robot", TIAGO_DUAL, "--tcp", "nowhere")
    assert status == 2
    assert f"{p}:1:1: error: unknown-frame: --tcp nowhere: the robot has no such frame" in out
    assert "Traceback" not in out


def test_the_command_exits_0_and_names_the_chain(tmp_path):
    import subprocess
    import sys

    p = write(tmp_path, "p.pnd", f"ROBOT {TALOS}\n{WAIT_ONLY}")
    done = subprocess.run(
        [sys.executable, "-m", "pendant", "check", str(p)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "using the chain base_link → torso_1_joint" in done.stdout
    assert "Traceback" not in done.stderr


def test_tcp_is_an_option_of_check_run_and_serve():
    parser = cli.build_parser()
    for command in (["check", "p.pnd"], ["run", "p.pnd"], ["serve"]):
        assert parser.parse_args([*command, "--tcp", "right_gripper"]).tcp == "right_gripper"


def test_run_on_a_tree_writes_the_chain(tmp_path, capsys):
    p = write(tmp_path, "p.pnd", "TOOL right_gripper\n" + SHORT_PTP[BAXTER])
    out_csv = tmp_path / "out.csv"
    status = cli.main(["run", str(p), "--robot", str(BAXTER), "--csv", str(out_csv)])
    err = capsys.readouterr().err
    assert status == 0, err
    assert "pendant run: note: tree-shaped robot: using the chain" in err
    with open(out_csv, newline="") as f:
        header = next(csv.reader(f))
    assert header[2:9] == [f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]


def test_a_tree_with_casters_without_limits_loads():
    # tiago_dual's caster joints have no <limit>: held fixed, they need none
    robot = Robot.load(TIAGO_DUAL, tcp_frame="hand_right_grasping_frame")
    assert robot.joint_names[1] == "arm_right_1_joint"
    assert "caster_front_left_1_joint" in robot.locked_joints


def test_a_check_loads_no_mesh(tmp_path):
    # a copy of baxter's URDF whose meshes cannot be found: checking does not need them
    p = write(tmp_path, "baxter.urdf", BAXTER.read_text())
    prog = write(tmp_path, "p.pnd", WAIT_ONLY)
    report = check_program(prog, str(p))
    assert report.ok and report.notes


# ---------------------------------------------------------------- small arms, bases
ONE = """<robot name="one"><link name="base"/><link name="l1"/><link name="tip"/>
<joint name="j1" type="{kind}"><parent link="base"/><child link="l1"/><axis xyz="{axis}"/>
<limit lower="-1" upper="1" velocity="1"/></joint>
<joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.5 0 0"/>
</joint></robot>"""
TWO = """<robot name="two"><link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" velocity="1"/></joint>
<joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/>
<axis xyz="1 0 0"/><limit lower="0" upper="0.2" velocity="0.5"/></joint>
<joint name="t" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.1 0 0"/>
</joint></robot>"""


@pytest.mark.parametrize(
    "urdf, motion",
    [
        (ONE.format(kind="revolute", axis="0 0 1"), "PTP J(30)\nPTP J(-30) v=20%"),
        (ONE.format(kind="prismatic", axis="1 0 0"), "PTP J(200)\nPTP J(-100)"),
        (TWO, "PTP J(30, 100)\nPTP J(-30, 0)"),
        # the TCP on the axis of the only joint: it turns without travelling (no position
        # row moves; this was the IndexError of pendant serve)
        (ONE.format(kind="revolute", axis="1 0 0"), "PTP J(30)\nPTP J(-30) v=20%"),
    ],
    ids=["1R", "1P", "RP", "1R-on-axis"],
)
def test_one_and_two_joint_arms_check_run_and_open_in_the_pendant(tmp_path, capsys, urdf, motion):
    u = write(tmp_path, "arm.urdf", urdf)
    p = write(tmp_path, "p.pnd", f"WAIT 0.2s\n{motion}\nWAIT 0.1s\n")
    status, out = check(capsys, p, "--robot", u)
    assert status == 0, out
    out_csv = tmp_path / "out.csv"
    status = cli.main(["run", str(p), "--robot", str(u), "--csv", str(out_csv)])
    assert status == 0, capsys.readouterr().err
    assert len(out_csv.read_text().splitlines()) > 3
    # the web pendant's set-up and a few control ticks, headless
    from tests.support.app import running_app

    robot = Robot.load(u)
    with running_app(tmp_path, robot, "p.pnd", run_loop=False) as app:
        app.controller.tick(0.01)
        assert app.controller.last_snapshot.q.shape == (robot.dof,)


def test_a_floating_root_joint_holds_the_base_at_the_origin(tmp_path):
    text = ONE.format(kind="revolute", axis="0 0 1").replace(
        '<link name="base"/>',
        '<link name="world"/><link name="base"/><joint name="root" type="floating">'
        '<parent link="world"/><child link="base"/></joint>',
    )
    robot = Robot.load(write(tmp_path, "floating.urdf", text))
    assert robot.dof == 1 and "root" not in robot.joint_names
    assert any("base is fixed at the origin" in n for n in robot.notes)
    np.testing.assert_allclose(robot.fk([0.0])[:3, 3], [0.5, 0, 0], atol=1e-12)


# ---------------------------------------------------------------- zero velocity limits
ZERO = TWO.replace('velocity="1"', 'velocity="0"').replace('velocity="0.5"', 'velocity="0"')


def test_zero_velocity_limits_are_refused_with_what_to_do(tmp_path):
    u = write(tmp_path, "arm.urdf", ZERO)
    with pytest.raises(RobotLoadError) as info:
        Robot.load(u)
    message = str(info.value)
    assert "joint 'j1' has velocity limit 0 in the URDF" in message
    assert "positive velocity limit" in message and "robot.toml" in message
    assert "[velocity_limits] j1 = ... [deg/s]" in message and str(u) in message


def test_a_robot_toml_gives_velocity_limits_in_deg_and_mm_per_second(tmp_path):
    write(tmp_path, "arm.urdf", ZERO)
    toml = write(tmp_path, "robot.toml", 'urdf = "arm.urdf"\n[velocity_limits]\nj1 = 90\n')
    with pytest.raises(RobotLoadError) as info:
        Robot.load(tmp_path)
    assert "joint 'j2'" in str(info.value) and f"add it to {toml}" in str(info.value)
    assert "[mm/s]" in str(info.value)
    write(tmp_path, "robot.toml", 'urdf = "arm.urdf"\n[velocity_limits]\nj1 = 90\nj2 = 250\n')
    robot = Robot.load(tmp_path)
    np.testing.assert_allclose(robot.velocity_limits, [math.pi / 2, 0.25])
    write(tmp_path, "robot.toml", 'urdf = "arm.urdf"\n[velocity_limits]\ndefault = 45\n')
    np.testing.assert_allclose(Robot.load(tmp_path).velocity_limits, [math.pi / 4, 0.045])
    p = write(tmp_path, "p.pnd", "PTP J(30, 100)\nWAIT 0.1s\n")
    assert check_program(p, str(tmp_path)).ok


@pytest.mark.parametrize(
    "table, expected",
    [("j1 = -5\nj2 = 10", "must be positive"), ("j9 = 10", "not moving joints")],
)
def test_bad_velocity_limits_in_a_robot_toml(tmp_path, table, expected):
    write(tmp_path, "arm.urdf", ZERO)
    write(tmp_path, "robot.toml", f'urdf = "arm.urdf"\n[velocity_limits]\n{table}\n')
    with pytest.raises(RobotLoadError, match=expected):
        Robot.load(tmp_path)


def test_a_zero_velocity_limit_off_the_chain_does_not_matter():
    # romeo's hands have velocity limit 0; its default chain ends at the wrist
    robot = Robot.load(ROMEO)
    assert "LHand" in robot.locked_joints and np.all(robot.velocity_limits > 0)
    with pytest.raises(RobotLoadError, match="'LHand' has velocity limit 0"):
        Robot.load(ROMEO, tcp_frame="LFinger13Link")  # a chain through the hand
