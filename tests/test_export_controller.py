"""The robot.toml's ``[controller]`` applied by every exporter: per-axis signs and zero
offsets, the controller's own base frame and flange. A test-only robot (a shipped robot's
folder copied, its ``[controller]`` replaced by one that changes everything) is exported with
the shipped examples; the files are read back with the independent readers of
``tests/support/export.py`` and compared with values computed here from the table's numbers
(scipy for the offsets' rotations): every joint target = sign * q + offset within 0.001 deg,
every pose = T_root_base^-1 * FK within 0.01 mm and 0.001 deg, the tool data =
T_root_flange^-1 * T_root_tcp, confdata and Turn from the controller's axes.

Then the table's validation: every mistake a load error at its robot.toml line."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys

import numpy as np
import pytest
from rapidchecker.cli import check_file
from scipy.spatial.transform import Rotation

from pendant.check import open_program
from pendant.errors import RobotLoadError
from pendant.execution import plan_program
from pendant.export.common import (
    controller_axes,
    controller_base,
    flange_tcp,
    joints_from_controller,
)
from pendant.importing import import_text
from pendant.kinematics import Robot
from tests.support.export import (
    ROOT,
    assert_pose,
    export,
    krl_T,
    rapid_pose,
    rapid_target,
    read_krl,
    read_module,
    read_script,
)

DEG = math.pi / 180
SIGN = [-1, 1, -1, 1, -1, 1]
OFFSET = [10.0, -90.0, 90.0, 0.0, 5.0, 180.0]  # [deg]
BASE_OFFSET = [100.0, -50.0, 200.0, 30.0, 10.0, -20.0]  # X Y Z [mm], A B C [deg]
FLANGE_OFFSET = [0.0, 5.0, 10.0, 90.0, 0.0, 0.0]

CASES = {  # format: (shipped robot, base_frame, programs)
    "krl": ("kr6_r900", "base_link", ["pick_place_kr6", "frames_kr6"]),
    "rapid": ("irb120", None, ["pick_place_irb120", "weld_irb120"]),
    "urscript": ("ur5", "base", ["pick_place_ur5", "weld_ur5"]),
}


FRAMES_KR6 = """robot kr6_r900
tool tool0 X(0, 0, 100, 0, 0, 0)
BASE plate = X(420, 0, 150, 90, 0, 0)
POINT start = J(0, -60, 110, 0, 40, 0)
ptp start
lin X(0, 0, 50, 0, 180, 0) IN plate v=100mm/s zone=5mm
circ X(50, 50, 50, 0, 180, 0) IN plate X(0, 100, 50, 0, 180, 0) IN plate v=50mm/s
ptp X(400, -100, 300, 0, 180, 0) v=40% a=30%
"""


def _program(tmp_path, name: str):
    if name == "frames_kr6":
        path = tmp_path / "frames_kr6.pnd"
        path.write_text(FRAMES_KR6, encoding="utf-8")
        return path
    return ROOT / "programs" / f"{name}.pnd"


def _xyzabc(v) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("ZYX", v[3:], degrees=True).as_matrix()
    T[:3, 3] = np.asarray(v[:3]) / 1000.0
    return T


def _test_robot(tmp_path, shipped: str, base_frame: str | None) -> str:
    """A copy of robots/SHIPPED in tmp_path with a [controller] that changes everything."""
    folder = tmp_path / shipped
    shutil.copytree(ROOT / "robots" / shipped, folder)
    toml = folder / "robot.toml"
    text = toml.read_text(encoding="utf-8").split("[controller]")[0]
    kind = {"kr6_r900": "kuka", "irb120": "abb", "ur5": "ur"}[shipped]
    text += (
        f'[controller]\nkind = "{kind}"\naxis_sign = {SIGN}\naxis_offset_deg = {OFFSET}\n'
        + (f'base_frame = "{base_frame}"\n' if base_frame else "")
        + f"base_offset = {BASE_OFFSET}\nflange_offset = {FLANGE_OFFSET}\n"
    )
    toml.write_text(text, encoding="utf-8")
    return str(folder)


def _expected(robot, base_frame):
    """(T_base_root, T_flange_tcp) from the table's numbers, q -> controller axes [deg]."""
    T_root_base = np.eye(4) if base_frame is None else robot.frame_pose(robot.home, base_frame)
    T_base_root = np.linalg.inv(T_root_base @ _xyzabc(BASE_OFFSET))
    T_root_flange = robot.frame_pose(robot.home, "tool0") @ _xyzabc(FLANGE_OFFSET)
    T_flange_tcp = np.linalg.inv(T_root_flange) @ robot.fk(robot.home)

    def axes(q):
        return np.array(SIGN) * np.degrees(q) + np.array(OFFSET)

    return T_base_root, T_flange_tcp, axes


def _plans(path, spec):
    program, robot, unusable = open_program(path, spec)
    assert unusable is None
    checked = plan_program(program, robot)
    assert checked.ok
    exact = plan_program(program, robot, zones=False)
    return program, exact, {s.line: s for s in exact.segments}


def test_the_helpers_apply_the_table(tmp_path):
    spec = _test_robot(tmp_path, "kr6_r900", "base_link")
    robot = Robot.load(spec)
    T_base_root, T_flange_tcp, axes = _expected(robot, "base_link")
    q = np.radians([10.0, -80.0, 70.0, 5.0, 30.0, -20.0])
    assert controller_axes(robot, q) == pytest.approx(axes(q), abs=1e-12)
    assert joints_from_controller(robot, controller_axes(robot, q)) == pytest.approx(q, abs=1e-12)
    assert np.allclose(controller_base(robot), T_base_root, atol=1e-12)
    assert np.allclose(flange_tcp(robot), T_flange_tcp, atol=1e-12)
    shipped = Robot.load("kr6_r900")
    assert np.array_equal(controller_base(shipped), np.eye(4))
    assert controller_axes(shipped, q) == pytest.approx(np.degrees(q), abs=1e-12)


@pytest.mark.parametrize("name", CASES["krl"][2])
def test_krl_applies_the_controller(tmp_path, name):
    shipped, base_frame, _ = CASES["krl"]
    spec = _test_robot(tmp_path, shipped, base_frame)
    path = _program(tmp_path, name)
    out = tmp_path / f"{name}.src"
    result = export(path, "--to", "krl", "--robot", spec, "-o", out)
    assert result.returncode == 0, result.stderr
    krl = read_krl(out.read_text(encoding="utf-8"), out.with_suffix(".dat").read_text("utf-8"))
    program, exact, segs = _plans(path, spec)
    robot = exact.robot
    T_base_root, T_flange_tcp, axes = _expected(robot, base_frame)
    assert_pose(krl_T(krl["decl"]["TOOL_DATA_PND"][1]), T_flange_tcp, "$TOOL")
    for frame_name, fd in program.frames.items():
        T_frame = krl_T(krl["decl"][f"BASE_{frame_name.upper()}"][1])
        assert_pose(T_frame, T_base_root @ _xyzabc(fd.position.values), frame_name)
    seen = 0
    for move in krl["moves"]:
        if move[0] == "WAIT":
            continue
        kind, line, names, _, state = move
        seg = segs[line]
        base = state["$BASE"]
        T_base = np.eye(4) if base == "$NULLFRAME" else krl_T(krl["decl"][base][1])
        decl_kind, values = krl["decl"][names[1] if kind == "CIRC" else names[0]]
        a = axes(seg.q_end)
        if decl_kind == "E6AXIS":
            read = np.array([values[f"A{i}"] for i in range(1, 7)])
            assert np.max(np.abs(read - a)) <= 0.001, f"line {line}"
        else:
            T = T_base @ krl_T(values)
            assert_pose(T, T_base_root @ robot.fk(seg.q_end), f"line {line}")
            # T of the axes as written (to 1e-6 deg: -1e-15 deg of solver noise is 0)
            assert int(values["T"]) == sum(2**i for i in range(6) if round(a[i], 6) < 0)
        if kind == "PTP":
            assert int(state["$VEL_AXIS[6]"]) == round(100 * program_v(program, line))
        seen += 1
    assert seen == sum(1 for s in program.statements if hasattr(s, "targets"))


def program_v(program, line: int) -> float:
    return next(st for st in program.statements if st.line == line).param("v")


@pytest.mark.parametrize("name", CASES["rapid"][2])
def test_rapid_applies_the_controller(tmp_path, name):
    shipped, base_frame, _ = CASES["rapid"]
    spec = _test_robot(tmp_path, shipped, base_frame)
    path = ROOT / "programs" / f"{name}.pnd"
    result = export(path, "--to", "rapid", "--robot", spec)
    assert result.returncode == 0, result.stderr
    assert check_file(result.stdout) == []
    mod = read_module(result.stdout)
    program, exact, segs = _plans(path, spec)
    robot = exact.robot
    T_base_root, T_flange_tcp, axes = _expected(robot, base_frame)
    assert_pose(rapid_pose(mod["data"]["tPendant"][1][0:7]), T_flange_tcp, "tooldata")
    for frame_name, fd in program.frames.items():
        _, w = mod["data"][f"wobj_{frame_name}"]
        assert_pose(rapid_pose(w[1:8]), T_base_root @ _xyzabc(fd.position.values), frame_name)
    last = {m[1]: m for m in mod["moves"]}
    for move in mod["moves"]:
        if move[0] == "WaitTime":
            continue
        kind, line, args = move
        seg = segs[line]
        a = axes(seg.q_end)
        if kind == "MoveAbsJ":
            _, jv = mod["data"][args[0]]
            assert np.max(np.abs(np.array(jv[:6]) - a)) <= 0.001, f"line {line}"
            continue
        if move is not last[line]:
            continue  # an arc's inner end of a split CIRC: the last closes the sweep
        wobj = next((x.split(":=")[1] for x in args if x.startswith("tPendant\\WObj")), None)
        T, cf = rapid_target(mod, args[1] if kind == "MoveC" else args[0], wobj)
        assert_pose(T, T_base_root @ robot.fk(seg.q_end), f"line {line}")
        a6 = np.round(a, 6)
        assert cf[:3] == [math.floor(a6[i] / 90) for i in (0, 3, 5)], f"line {line}"
        assert cf[3] & 1 == int(a6[4] < 0), f"line {line}: cfx's axis-5 bit"


@pytest.mark.parametrize("name", CASES["urscript"][2])
def test_urscript_applies_the_controller(tmp_path, name):
    shipped, base_frame, _ = CASES["urscript"]
    spec = _test_robot(tmp_path, shipped, base_frame)
    path = ROOT / "programs" / f"{name}.pnd"
    result = export(path, "--to", "urscript", "--robot", spec)
    assert result.returncode == 0, result.stderr
    script = read_script(result.stdout)
    program, exact, segs = _plans(path, spec)
    robot = exact.robot
    T_base_root, T_flange_tcp, axes = _expected(robot, base_frame)
    assert_pose(script["tcp"], T_flange_tcp, "set_tcp")
    last = {m[1]: m for m in script["moves"]}
    for move in script["moves"]:
        kind, line = move[:2]
        if kind == "sleep":
            continue
        seg = segs[line]
        if kind == "movej":
            assert np.max(np.abs(move[2] - np.radians(axes(seg.q_end)))) <= 0.001 * DEG
        elif move is last[line]:
            T = move[2] if kind == "movel" else move[3]
            assert_pose(T, T_base_root @ robot.fk(seg.q_end), f"line {line}")


# ---- validation: every mistake at its line of robot.toml ----

KR6 = ROOT / "robots" / "kr6_r900"
HEAD = f'urdf = "{KR6 / "kr6_r900.urdf"}"\ntcp_frame = "tool0"\n'
TABLE = '[controller]\nkind = "kuka"\naxis_sign = [1, 1, 1, 1, 1, 1]\n'


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('base_frame = "no_such_frame"', "base_frame 'no_such_frame' is not a frame"),
        ('base_frame = "link_1"', "base_frame 'link_1' must be fixed to the URDF's root"),
        ('flange_frame = "link_3"', "flange_frame 'link_3' must be on the arm's last link"),
        ("base_offset = [1, 2, 3]", "base_offset must be [X, Y, Z, A, B, C]"),
        ('flange_offset = [0, 0, 0, 0, 0, "x"]', "flange_offset must be [X, Y, Z, A, B, C]"),
        ("flange_offset = [0, 0, 0, 0, 0, nan]", "flange_offset must be"),
        ("base_frame = 3", "base_frame must name a frame"),
        ('base_fram = "base"', "has unknown key(s) ['base_fram']"),
    ],
)
def test_a_bad_controller_table_is_an_error_at_its_line(tmp_path, line, message):
    toml = tmp_path / "robot.toml"
    toml.write_text(HEAD + TABLE + "axis_offset_deg = [0, 0, 0, 0, 0, 0]\n" + line + "\n")
    with pytest.raises(RobotLoadError) as err:
        Robot.load(tmp_path)
    assert f"{toml}:7: [controller] {message}" in str(err.value)


def test_an_axis_count_error_names_its_line(tmp_path):
    toml = tmp_path / "robot.toml"
    toml.write_text(HEAD + '[controller]\nkind = "kuka"\n\naxis_sign = [1, 1, 1]\n')
    with pytest.raises(RobotLoadError, match=rf"{toml}:6: \[controller\] has 3 axes"):
        Robot.load(tmp_path)


def test_frames_on_the_root_and_the_last_link_load(tmp_path):
    (tmp_path / "robot.toml").write_text(
        HEAD + TABLE + 'base_frame = "base_link"\nflange_frame = "link_6"\n'
    )
    robot = Robot.load(tmp_path)
    assert (robot.controller.base_frame, robot.controller.flange_frame) == ("base_link", "link_6")
    # link_6 is tool0 turned -90 deg about y: the tool's 100 mm along tool0's z is along x
    tool = robot.with_tcp("tool0", tool=_xyzabc([0, 0, 100, 0, 0, 0]))
    T = flange_tcp(tool)
    assert T[:3, 3] == pytest.approx([0.1, 0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("to", sorted(CASES))
def test_export_import_undoes_the_controller(tmp_path, to):
    """Export -> import with a [controller] that changes every axis' sign and zero, the base
    and the flange: the imported program plans the same joints and poses (the importer
    undoes exactly what the exporter applied)."""
    shipped, base_frame, names = CASES[to]
    spec = _test_robot(tmp_path, shipped, base_frame)
    for name in names:
        program, exact, _ = _plans(_program(tmp_path, name), spec)
        folder = tmp_path / f"{name}_{to}"
        folder.mkdir()
        out = (
            folder
            / {"krl": f"{name}.src", "rapid": f"{name}.mod", "urscript": f"{name}.script"}[to]
        )
        done = subprocess.run(
            [sys.executable, "-m", "pendant", "export", str(_program(tmp_path, name)), "--robot",
             spec, "--to", to, "-o", str(out)],
            capture_output=True, text=True, cwd=ROOT, timeout=300, check=False,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        pnd = folder / f"{name}.pnd"
        pnd.write_text(import_text(str(out), robot_spec=spec), encoding="utf-8")
        _, exact_b, _ = _plans(pnd, spec)
        assert len(exact.segments) == len(exact_b.segments)
        for a, b in zip(exact.segments, exact_b.segments, strict=True):
            dq = math.degrees(float(np.max(np.abs(a.q_end - b.q_end))))
            assert dq <= 0.001, f"{name} line {a.line}: joints {dq:.6f} deg off after import"
            assert_pose(exact_b.robot.fk(b.q_end), exact.robot.fk(a.q_end), f"{name} {a.line}")
