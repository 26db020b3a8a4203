"""The web pendant's headless parts: validation, the programs folder, the program document,
jogging and the control loop (stepped deterministically with ``Controller.tick``)."""

from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from pendant.cell import validate
from pendant.cell.controller import Controller
from pendant.cell.document import ProgramDocument, next_name, uses_of
from pendant.cell.jogging import advance_pose, jog_twist, limit_tcp_speed, pose_error
from pendant.cell.store import MAX_PROGRAM_BYTES, ProgramStore
from pendant.errors import Refused
from pendant.language import parse_program
from pendant.web.listing import render_listing
from pendant.web.security import bind_warning, is_loopback, origin_allowed

PROGRAM = """\
# a short program
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(20, -80, 80, -90, -90, 0)
PTP a v=100%
LIN home v=250mm/s
WAIT 0.1s
"""
HOME_DEG = [0, -90, 90, -90, -90, 0]


@pytest.fixture
def store(programs):
    return ProgramStore(programs)


@pytest.fixture
def controller(ur5):
    return Controller(ur5, parse_program(PROGRAM), enabling_switch=False)


def test_headless_modules_do_not_import_viser():
    # everything below the web view: the cell (controller, jogging, document, store,
    # validation), checking, execution, the CLI
    code = (
        "import sys\n"
        "import pendant.cell, pendant.cell.session, pendant.cell.validate, pendant.cell.store\n"
        "import pendant.cell.document, pendant.cell.jogging, pendant.cell.controller\n"
        "import pendant.check, pendant.cli, pendant.execution, pendant.language, pendant.motion\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'viser')\n"
        "assert not bad, bad\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr


# ---------------------------------------------------------------- validation
@pytest.mark.parametrize("name", ["p1", "_x", "pick_up_2", "A" * 32])
def test_valid_point_names(name):
    assert validate.point_name(f"  {name} ") == name


@pytest.mark.parametrize(
    "name",
    ["", "1p", "p-1", "p 1", "A" * 33, "PTP", "lin", "J", "x", "p1;rm", "../p", "é", None, 3],
)
def test_invalid_point_names_are_refused(name):
    with pytest.raises(Refused, match="Point name"):
        validate.point_name(name)


@pytest.mark.parametrize(
    "name",
    [
        "../demo.pnd",
        "/etc/passwd",
        "a/b.pnd",
        ".hidden.pnd",
        "demo.txt",
        "demo",
        "de mo.pnd",
        "..pnd",
        "a\\b.pnd",
        "demo.pnd\x00",
        "x" * 70 + ".pnd",
        "~/a.pnd",
        None,
    ],
)
def test_invalid_program_names_are_refused(store, name):
    with pytest.raises(Refused):
        store.path(name)


def test_finite_and_choice():
    assert validate.finite("1.5", "v") == 1.5
    for bad in ("nan", float("inf"), "abc", None, [1]):
        with pytest.raises(Refused):
            validate.finite(bad, "v")
    assert validate.choice("a", ("a", "b"), "c") == "a"
    with pytest.raises(Refused, match="not one of a, b"):
        validate.choice("z", ("a", "b"), "c")


# ---------------------------------------------------------------- programs folder
def test_store_lists_only_programs_inside(tmp_path, store):
    outside = tmp_path / "outside.pnd"  # beside the programs folder
    outside.write_text("ROBOT ur5\n")
    (store.root / "link.pnd").symlink_to(outside)
    (store.root / "notes.txt").write_text("x")
    (store.root / "sub.pnd").mkdir()
    assert store.names() == ["demo.pnd"]
    with pytest.raises(Refused, match="link"):
        store.read("link.pnd")
    with pytest.raises(Refused, match="link"):
        store.write("link.pnd", "ROBOT ur5\n")
    assert outside.read_text() == "ROBOT ur5\n"


def test_store_write_is_atomic_with_backup(store):
    store.write("demo.pnd", "ROBOT ur5\n")
    assert store.read("demo.pnd") == "ROBOT ur5\n"
    assert (store.root / "demo.pnd.bak").read_text() == PROGRAM
    assert not [p for p in store.root.iterdir() if p.name.endswith(".tmp")]
    with pytest.raises(Refused, match="NUL"):
        store.write("demo.pnd", "a\x00b")
    with pytest.raises(Refused, match="longer"):
        store.write("demo.pnd", "#" * (MAX_PROGRAM_BYTES + 1))


def test_unused_name(store):
    assert store.unused_name("new.pnd") == "new.pnd"
    assert store.unused_name("demo.pnd") == "demo-2.pnd"


# ---------------------------------------------------------------- document
def test_teach_appends_then_touch_up_needs_confirmation(store):
    doc = ProgramDocument(store, "demo.pnd", robot_name="ur5")
    seen = []
    doc.subscribe(seen.append)
    assert doc.teach("p1", [10, -90, 90, -90, -90, 0]) == "added"
    text = (store.root / "demo.pnd").read_text()
    assert "POINT p1 = J(10, -90, 90, -90, -90, 0)\n" in text
    assert text.index("POINT a") < text.index("POINT p1") < text.index("PTP a")
    with pytest.raises(Refused, match="confirm"):
        doc.teach("p1", HOME_DEG)
    assert doc.teach("p1", [11.5, -90, 90, -90, -90, 0], touch_up=True) == "touched-up"
    assert "POINT p1 = J(11.5, -90, 90, -90, -90, 0)" in (store.root / "demo.pnd").read_text()
    assert len(seen) == 2 and "p1" in seen[-1].program.points
    assert [c.origin for c in seen] == ["teach p1", "touch-up p1"]
    assert [c.version for c in seen] == [2, 3]


def test_teach_keeps_an_edit_made_meanwhile(store):
    doc = ProgramDocument(store, "demo.pnd", robot_name="ur5")
    (store.root / "demo.pnd").write_text(PROGRAM + "# added by an editor\n")
    doc.teach("p2", HOME_DEG)
    text = (store.root / "demo.pnd").read_text()
    assert "# added by an editor" in text and "POINT p2" in text


def test_rename_and_delete(store):
    doc = ProgramDocument(store, "demo.pnd", robot_name="ur5")
    doc.rename("a", "approach")
    text = (store.root / "demo.pnd").read_text()
    assert "POINT approach = J(" in text and "PTP approach v=100%" in text
    with pytest.raises(Refused, match="used on line 5"):
        doc.delete("approach")
    doc.teach("spare", HOME_DEG)
    doc.delete("spare")
    assert "spare" not in (store.root / "demo.pnd").read_text()
    with pytest.raises(Refused, match="exists"):
        doc.rename("approach", "home")
    with pytest.raises(Refused, match="not a point"):
        doc.rename("nope", "x1")


def test_new_document_is_created_at_the_first_change(store):
    doc = ProgramDocument(store, "fresh.pnd", robot_name="ur5")
    assert not doc.saved and doc.program.robot.spec == "ur5"
    doc.teach("p1", HOME_DEG)
    assert (store.root / "fresh.pnd").read_text().startswith("# program created by the pendant")


def test_upload_validates_name_size_and_encoding(store):
    doc = ProgramDocument(store, "demo.pnd", robot_name="ur5")
    assert doc.upload("cell.pnd", b"ROBOT ur5\n") == "cell.pnd"
    assert doc.upload("cell.pnd", b"ROBOT ur5\n# v2\n") == "cell-2.pnd"
    assert doc.name == "cell-2.pnd"
    for name in ("../evil.pnd", "/tmp/evil.pnd", "evil.sh", "sub/evil.pnd"):
        with pytest.raises(Refused):
            doc.upload(name, b"ROBOT ur5\n")
    with pytest.raises(Refused, match="UTF-8"):
        doc.upload("bin.pnd", b"\xff\xfe\x00")
    with pytest.raises(Refused, match="at most"):
        doc.upload("big.pnd", b"#" * (MAX_PROGRAM_BYTES + 1))
    assert sorted(p.name for p in store.root.iterdir()) == ["cell-2.pnd", "cell.pnd", "demo.pnd"]


def test_names_helpers():
    assert next_name("p7", {"p8"}) == "p9"
    assert next_name("pick", set()) == "pick_2"
    assert uses_of(parse_program(PROGRAM), "a") == [5]


# ---------------------------------------------------------------- listing
def test_listing_escapes_program_text_and_marks_lines():
    from pendant.findings import Finding

    prog = parse_program("# <script>alert(1)</script>\nPTP nowhere\n")
    html = render_listing(prog, prog.errors, current_line=2, state="running")
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert "unknown-point" in html and "background:#ffe066" in html
    f = Finding("syntax", "error", "<b>bad</b>", line=1)
    assert "&lt;b&gt;bad&lt;/b&gt;" in render_listing(prog, [f])


def test_a_long_program_line_wraps_under_its_text_not_its_number():
    import re

    long = "CIRC a b v=200mm/s angle=360deg   # " + "a long comment " * 8
    prog = parse_program(f"POINT a = J(0, 0, 0, 0, 0, 0)\nPOINT b = J(1, 0, 0, 0, 0, 0)\n{long}\n")
    row = re.search(r'<div data-line="3" style="([^"]*)"', render_listing(prog)).group(1)
    assert "white-space:pre-wrap" in row and "overflow-wrap:anywhere" in row
    # a hanging indent as wide as the number and the marker ("  3 ▶ ")
    assert "text-indent:-6ch" in row and "6ch" in row.split("padding-left:")[1]


# ---------------------------------------------------------------- security helpers
def test_origin_check():
    assert origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", loopback_only=True)
    assert origin_allowed("http://localhost:8080", "localhost:8080", loopback_only=True)
    assert origin_allowed(None, "127.0.0.1:8080", loopback_only=True)  # not a browser
    assert not origin_allowed("http://evil.example", "127.0.0.1:8080", loopback_only=True)
    assert not origin_allowed("null", "127.0.0.1:8080", loopback_only=True)
    # DNS rebinding: the attacker's name resolves to 127.0.0.1, same origin for the browser
    assert not origin_allowed("http://evil.example:8080", "evil.example:8080", loopback_only=True)
    assert origin_allowed("http://cell-3:8080", "cell-3:8080", loopback_only=False)
    assert not origin_allowed("http://evil.example", "cell-3:8080", loopback_only=False)


def test_bind_warning_for_other_interfaces():
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert bind_warning("127.0.0.1") is None
    assert "WARNING" in bind_warning("0.0.0.0") and "access token" in bind_warning("0.0.0.0")


# ---------------------------------------------------------------- jogging maths
def test_jog_twist_axes_and_frames():
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # tool rotated 90 deg
    assert np.allclose(jog_twist("X", 1, "base", R, linear=0.1, angular=0.5), [0.1, 0, 0, 0, 0, 0])
    assert np.allclose(
        jog_twist("X", -1, "tool", R, linear=0.1, angular=0.5), [0, -0.1, 0, 0, 0, 0]
    )
    assert np.allclose(jog_twist("A", 1, "base", R, linear=0.1, angular=0.5), [0, 0, 0, 0, 0, 0.5])
    assert np.allclose(jog_twist("C", 1, "tool", R, linear=0.1, angular=0.5), [0, 0, 0, 0, 0.5, 0])
    T = advance_pose(np.eye(4), np.array([0.1, 0, 0, 0, 0, 0.5]), 2.0)
    dp, dr = pose_error(np.eye(4), T)
    assert np.allclose(dp, [0.2, 0, 0]) and np.allclose(dr, [0, 0, 1.0])


def test_limit_tcp_speed(ur5):
    q = ur5.home
    q_next = q + np.radians([30, 0, 0, 0, 0, 0])
    out = limit_tcp_speed(ur5, q, q_next, 0.02, 0.25)
    d = np.linalg.norm(ur5.fk(out)[:3, 3] - ur5.fk(q)[:3, 3])
    assert d <= 0.25 * 0.02 * 1.001 and d > 0.25 * 0.02 * 0.9


# ---------------------------------------------------------------- controller
def tcp_speeds(c: Controller, dt: float, steps: int) -> list[float]:
    return [c.tick(dt).tcp_speed for _ in range(steps)]


def test_joint_jog_follows_the_latest_target_at_a_limited_rate(controller, ur5):
    c = controller
    c.set_jog_override(1.0)
    for v in (5.0, 10.0, 15.0):  # three quick slider values: only the last one counts
        c.set_joint(0, math.radians(v))
    snap = c.tick(0.02)
    step = snap.q[0] - ur5.home[0]
    assert 0 < step <= ur5.velocity_limits[0] * 0.5 * 0.02 + 1e-12
    snap = c.run_until_idle(dt=0.02)
    assert math.degrees(snap.q[0]) == pytest.approx(15.0)
    assert c.joint_target is None and snap.activity == "idle"


def test_joint_targets_are_clamped_into_the_limits(controller, ur5):
    assert controller.set_joint(2, 99.0) == pytest.approx(ur5.upper_limits[2])
    assert controller.set_joint(2, -99.0) == pytest.approx(ur5.lower_limits[2])


def test_t1_limits_the_tcp_speed_of_every_manual_motion(controller):
    c = controller
    c.set_jog_override(1.0)
    c.set_joint(0, math.radians(90))
    speeds = tcp_speeds(c, 0.02, 40)
    assert max(speeds) <= 0.25 * 1.01 and max(speeds) > 0.2
    c.stop()
    c.set_mode("T2")
    c.set_joint(0, 0.0)
    assert max(tcp_speeds(c, 0.02, 40)) > 0.5  # T2: not limited to 250 mm/s


def test_held_cartesian_jog_moves_along_the_axis_and_stops_without_ticks(controller, ur5):
    c = controller
    c.set_jog_override(1.0)
    p0 = ur5.fk(c.q)[:3, 3]
    c.jog_hold("Z", 1, "base")
    for _ in range(10):
        c.tick(0.02)
    p1 = ur5.fk(c.q)[:3, 3]
    assert p1[2] - p0[2] == pytest.approx(0.25 * 0.2, rel=0.15)
    assert np.linalg.norm((p1 - p0)[:2]) < 1e-3
    time.sleep(0.35)  # no hold tick for longer than the deadman timeout
    snap = c.tick(0.02)
    assert snap.activity == "idle" and not c._active()


def test_release_stops_at_once_and_late_ticks_are_ignored(controller):
    c = controller
    c.jog_hold("X", -1, "tool")
    c.tick(0.02)
    c.jog_release("X", -1, "tool")
    c.jog_hold("X", -1, "tool")  # a tick overtaken by the release
    assert c.tick(0.02).activity == "idle"


def test_cartesian_increment_reaches_its_goal(controller, ur5):
    c = controller
    T0 = ur5.fk(c.q)
    c.jog_increment("Y", 1, "base", distance=0.01, angle=math.radians(1))
    c.run_until_idle(dt=0.02)
    dp, dr = pose_error(T0, ur5.fk(c.q))
    assert dp == pytest.approx([0, 0.01, 0], abs=5e-5) and np.linalg.norm(dr) < 1e-3
    c.jog_increment("A", -1, "tool", distance=0.01, angle=math.radians(5))
    c.run_until_idle(dt=0.02)
    dp, dr = pose_error(T0, ur5.fk(c.q))
    assert np.linalg.norm(dr) == pytest.approx(math.radians(5), abs=1e-3)


def test_jogging_out_of_a_singularity_and_off_a_joint_limit(ur5):
    q = np.radians([0, -90, 90, -90, 0, 0])  # wrist singularity: axes 4 and 6 aligned
    c = Controller(ur5, parse_program(PROGRAM), enabling_switch=False)
    c._q = q.copy()
    assert c.tick(0.02).severity == "danger"
    c.jog_hold("X", 1, "base")  # Cartesian jog still moves (damped near the singularity)
    for _ in range(5):
        c.tick(0.02)
    assert np.linalg.norm(ur5.fk(c.q)[:3, 3] - ur5.fk(q)[:3, 3]) > 1e-3
    c.stop()
    c.set_joint(4, math.radians(-30))  # joint jog away always works
    snap = c.run_until_idle(dt=0.02)
    assert snap.severity == "ok"
    c._q = ur5.clip(np.r_[ur5.upper_limits[0], ur5.home[1:]])  # at a joint limit
    c.jog_joint_by(0, math.radians(5))  # further out: clamped, nothing moves
    assert c.tick(0.02).q[0] == pytest.approx(ur5.upper_limits[0])
    c.jog_joint_by(0, math.radians(-5))
    c.run_until_idle(dt=0.02)
    assert c.q[0] == pytest.approx(ur5.upper_limits[0] - math.radians(5))


def test_severity_has_hysteresis(controller, ur5):
    c = controller
    q = ur5.home.copy()
    states = []
    # sigma_min: -9 deg 0.043, -3.5 deg 0.017, -4 deg 0.019, -5 deg 0.024, -10.5 deg 0.050
    for deg in (-90, -20, -9, -3.5, -4, -5, -10.5, -30):
        q[4] = math.radians(deg)
        c._q = q.copy()
        states.append(c.tick(0.02).severity)
    assert states == ["ok", "ok", "warning", "danger", "danger", "warning", "warning", "ok"]


def test_program_runs_to_the_end_in_real_time_order(controller):
    c = controller
    events = []
    c.on_event(lambda e: events.append((e.kind, e.line)))
    plan = c.run()
    assert plan.ok
    with pytest.raises(Refused, match="running"):
        c.set_joint(0, 0.3)
    with pytest.raises(Refused, match="running"):
        c.run()
    snap = c.run_until_idle(dt=0.02)
    assert snap.program_state == "done"
    assert ("line-started", 5) in events and events[-1][0] == "done"
    assert c.program_time == pytest.approx(plan.cycle_time)


def test_t1_program_run_is_at_reduced_speed(controller):
    c = controller
    c.set_program_override(1.0)
    plan = c.run()
    speeds = [c.tick(0.004).tcp_speed for _ in range(int(plan.cycle_time / 0.004) + 5)]
    assert max(speeds) <= 0.25 * 1.05


def test_step_pause_resume_stop(controller):
    c = controller
    c.step()
    snap = c.run_until_idle(dt=0.02)
    assert snap.program_state == "paused" and snap.line == 6
    with pytest.raises(Refused, match="stop it"):
        c.jog_hold("X", 1, "base")
    with pytest.raises(Refused):
        c.set_mode("AUT")
    c.run()  # continue
    c.tick(0.02)
    c.pause()
    assert c.program_state == "paused"
    c.stop()
    assert c.program_state == "stopped"
    c.set_joint(0, 0.1)  # jogging allowed again


def test_aut_mode_refuses_jogging(controller):
    controller.set_mode("AUT")
    for action in (
        lambda: controller.set_joint(0, 0.1),
        lambda: controller.jog_hold("X", 1, "base"),
        lambda: controller.goto(controller.q),
    ):
        with pytest.raises(Refused, match="AUT"):
            action()
    with pytest.raises(Refused, match="not one of"):
        controller.set_mode("T3")


def test_goto_plays_a_ptp_at_jog_speed(controller, ur5):
    c = controller
    target = np.radians([30, -70, 100, -120, -90, 0])
    traj = c.goto(target, "p1")
    assert traj.ok and c.goto_active
    with pytest.raises(Refused, match="Go to"):
        c.set_joint(0, 0.0)
    snap = c.run_until_idle(dt=0.02)
    assert np.allclose(snap.q, target) and not c.goto_active


def test_loop_thread_survives_a_failing_listener(ur5):
    c = Controller(ur5, parse_program(PROGRAM), enabling_switch=False)
    notices = []
    c.on_notice(notices.append)
    calls = {"n": 0}

    def bad(snap):
        calls["n"] += 1
        if calls["n"] == 3:
            raise RuntimeError("boom")

    c.on_snapshot(bad)
    c.start()
    try:
        c.set_joint(0, 0.2)
        deadline = time.monotonic() + 10
        while c.joint_target is not None and time.monotonic() < deadline:
            time.sleep(0.02)
        c.set_joint(0, 0.3)  # the loop is still alive
        while c.joint_target is not None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert c.q[0] == pytest.approx(0.3)
        assert any("boom" in n.message for n in notices)
    finally:
        c.close()


def test_the_listing_numbers_lines_as_the_parser_does():
    # a form feed or a line separator inside a comment is not a line break for the parser
    program = parse_program("# a\x0cb\u2028c\nPOINT p = J(1, 2)\nPTP q\n")
    html = render_listing(program, program.errors)
    assert 'data-line="3"' in html and 'data-line="4"' not in html
    assert program.errors[0].line == 3 and "unknown-point" in html
