"""The web pendant's GUI logic, in-process: setting a viser handle's value from Python calls
its callbacks synchronously (with ``event.client`` None), as a browser's input would; the
control loop is stepped with ``controller.tick`` so that every test is deterministic."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from viser import GuiEvent, UploadedFile

from pendant.web.panels.jog import CARTESIAN_MODES
from pendant.web.scene import PATH_COLORS, sigma_colors
from tests.support.app import running_app, settle

PROGRAM = """\
# a short program
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(20, -80, 80, -90, -90, 0)
PTP a v=100%
LIN home v=250mm/s
WAIT 0.1s
"""


@pytest.fixture
def programs(programs):
    """demo.pnd and a second program."""
    (programs / "other.pnd").write_text(
        "ROBOT ur5\nPOINT z = J(0, -90, 90, -90, -90, 0)\n", encoding="utf-8"
    )
    return programs


@pytest.fixture
def app(programs, ur5):
    """The app on demo.pnd, its control loop stepped by the test (``settle``)."""
    with running_app(programs, ur5, "demo.pnd", run_loop=False) as a:
        yield a


def notes(app, level=None):
    return [n for n in app.ui.log if level is None or n.level == level]


def program_text(app):
    return (app.store.root / app.document.name).read_text(encoding="utf-8")


def press(button):
    """What a browser's click does."""
    button.value = True


def upload(button, name, content):
    """What viser does when a browser's upload completes."""
    button._impl.value = UploadedFile(name, content)
    for cb in button._impl.update_cb:
        cb(GuiEvent(client=None, client_id=None, target=button))


def hold(button, ticks=1):
    """What a browser sends while a button is held."""
    for cbs in button._impl.hold_cbs_from_freq.values():
        for cb in cbs:
            for _ in range(ticks):
                cb(GuiEvent(client=None, client_id=None, target=button))


# ---------------------------------------------------------------- layout
def test_layout_tabs_units_and_protections(app, ur5):
    labels = [s.label for s in app.jog.sliders]
    assert labels == [f"J{i} [deg]" for i in range(1, 7)]
    assert all(n in s.hint for n, s in zip(ur5.joint_names, app.jog.sliders, strict=True))
    assert app.jog.sliders[2].min == pytest.approx(-180) and app.jog.sliders[2].max == 180
    assert set(app.protections) == {"share-url", "origin", "values-only", "upload-size"}
    assert "T1" in app.status.mode_html.content and "250 mm/s" in app.status.mode_html.content
    assert not app.status.banner.visible


# ---------------------------------------------------------------- jogging
def test_joint_slider_moves_the_robot(app):
    app.jog.sliders[0].value = 20.0
    snap = settle(app)
    assert math.degrees(snap.q[0]) == pytest.approx(20.0)
    assert app.scene.meshes._q[0] == pytest.approx(math.radians(20.0))
    assert "X" in app.status.readout.content
    assert app.renders > 1


def test_slider_values_are_clamped_and_nan_refused(app, ur5):
    s = app.jog.sliders[2]
    s.value = 999.0
    assert s.value == pytest.approx(180.0)  # shown clamped
    assert app.controller.joint_target[2] == pytest.approx(ur5.upper_limits[2])
    app.controller.stop()
    settle(app)
    s.value = float("nan")
    assert "finite" in notes(app, "warning")[-1].body
    assert math.isfinite(s.value)


def test_step_buttons_use_the_increment(app):
    app.jog.increment.value = "10 mm | 10°"
    app.jog.steps[1].value = "+"
    snap = settle(app)
    assert math.degrees(snap.q[1]) == pytest.approx(-80.0)
    app.jog.steps[1].value = "−"
    assert math.degrees(settle(app).q[1]) == pytest.approx(-90.0)
    app.jog.steps[1].value = "++"  # forged
    assert "not one of" in notes(app, "warning")[-1].body
    app.jog.increment.value = "1000 mm | 1000°"  # forged
    assert app.jog.increment.value == "1 mm | 1°"


def test_cartesian_hold_and_step(app, ur5):
    p0 = ur5.fk(app.controller.q)[:3, 3]
    hold(app.jog.cart_buttons[("Y", 1)])
    for _ in range(5):
        app.controller.tick(0.02)
    press(app.jog.cart_buttons[("Y", 1)])  # released
    snap = settle(app)
    moved = ur5.fk(snap.q)[:3, 3] - p0
    assert moved[1] > 0.005 and abs(moved[0]) < 1e-3
    app.jog.cart_mode.value = CARTESIAN_MODES[1]
    app.jog.increment.value = "5 mm | 5°"
    p1 = ur5.fk(snap.q)[:3, 3]
    press(app.jog.cart_buttons[("Z", -1)])
    p2 = ur5.fk(settle(app).q)[:3, 3]
    assert p2 - p1 == pytest.approx([0, 0, -0.005], abs=1e-4)


def test_gizmo_drag_solves_ik(app, ur5):
    T = ur5.fk(app.controller.q)
    T[:3, 3] += [0.05, 0.0, -0.05]
    app.gizmo_moved(T)
    snap = settle(app)
    assert np.allclose(snap.T_base_tcp, T, atol=1e-6)
    far = T.copy()
    far[:3, 3] = [3.0, 0, 0]
    from pendant.errors import Refused

    with pytest.raises(Refused, match="out of reach"):
        app.gizmo_moved(far)


def test_modes_change_the_indicator_and_what_is_allowed(app):
    app.status.mode.value = "AUT"
    app.controller.tick(0.02)
    assert 'data-mode="AUT"' in app.status.mode_html.content
    assert all(s.disabled for s in app.jog.sliders) and not app.scene.gizmo.visible
    app.jog.sliders[0].value = 30.0  # forged: the slider is disabled in the browser
    assert "AUT" in notes(app, "warning")[-1].body
    assert app.jog.sliders[0].value == pytest.approx(0.0)
    app.status.mode.value = "T9"  # forged
    assert app.status.mode.value == "AUT"
    app.status.mode.value = "T1"
    app.controller.tick(0.02)
    assert not any(s.disabled for s in app.jog.sliders) and app.scene.gizmo.visible


# ---------------------------------------------------------------- teaching
def test_teach_appends_a_point_to_the_file(app):
    app.jog.sliders[0].value = 15.0
    settle(app)
    app.teach.name.value = "p9"
    press(app.teach.teach)
    assert "POINT p9 = J(15, -90, 90, -90, -90, 0)" in program_text(app)
    assert app.teach.name.value == "p10"
    assert "p9" in app.teach.point.options
    assert "<b>p9</b>" in app.teach.table.content
    app.settle()  # the preview (markers, path) is replanned in the background
    assert len(app.scene._point_nodes) == 3
    assert notes(app, "success")[-1].title == "Point taught"


def test_touch_up_needs_confirmation(app):
    before = program_text(app)
    app.teach.name.value = "a"
    press(app.teach.teach)
    assert program_text(app) == before  # nothing yet: a confirmation is shown
    modal, ok, cancel = app.teach.last_modal
    press(cancel)
    assert program_text(app) == before
    press(app.teach.teach)
    _, ok, _ = app.teach.last_modal
    press(ok)
    assert "POINT a = J(0, -90, 90, -90, -90, 0)" in program_text(app)
    assert program_text(app).count("POINT a") == 1


def test_invalid_point_names_are_refused(app):
    before = program_text(app)
    for bad in ("1abc", "a b", "../x", "PTP", "x" * 40, "p1;rm -rf"):
        app.teach.name.value = bad
        press(app.teach.teach)
        assert "Point name" in notes(app, "warning")[-1].body
    assert program_text(app) == before


def test_rename_delete_and_go_to(app):
    app.teach.point.value = "a"
    app.teach.rename_to.value = "approach"
    press(app.teach.rename)
    assert "PTP approach" in program_text(app)
    app.teach.point.value = "approach"
    press(app.teach.goto)
    assert app.controller.goto_active
    snap = settle(app)
    assert np.degrees(snap.q) == pytest.approx([20, -80, 80, -90, -90, 0])
    press(app.teach.delete)  # used by a motion: refused
    assert "used on line" in notes(app, "warning")[-1].body
    app.teach.name.value = "spare"
    press(app.teach.teach)
    app.teach.point.value = "spare"
    press(app.teach.delete)
    assert "spare" not in program_text(app)
    app.teach.point.value = "no_such_point"  # forged
    press(app.teach.goto)
    assert notes(app, "warning")[-1].title == "Not done"


# ---------------------------------------------------------------- program
def test_run_to_the_end(app):
    press(app.program.run)
    assert app.controller.program_state == "running"
    assert app.teach.teach.disabled and app.program.run.disabled and not app.program.pause.disabled
    snap = settle(app)
    assert snap.program_state == "done"
    plan = app.controller.last_plan
    assert notes(app, "success")[-1].title == "Program done"
    assert app.plots.trajectory.duration == pytest.approx(plan.cycle_time)
    assert app.plots.positions.visible and len(app.plots.velocities.data) == 7
    assert app.program.progress.value == 100.0
    assert f"{plan.cycle_time:.2f} s" in app.program.summary.content
    assert not app.program.run.disabled and not app.teach.teach.disabled
    assert len(app.scene._trace_nodes) > 0


def test_forged_clicks_are_refused_while_a_program_runs(app):
    before = program_text(app)
    press(app.program.run)
    app.controller.tick(0.02)
    # every control below is disabled in the browsers; a forged message must still fail
    app.teach.name.value = "sneaky"
    press(app.teach.teach)
    press(app.program.run)
    app.program.file.value = "other.pnd"
    app.program.text.value = "ROBOT ur5\n"
    press(app.program.save)
    app.status.mode.value = "T2"
    app.jog.sliders[0].value = 45.0
    press(app.teach.goto)
    refusals = [n.body for n in notes(app, "warning")]
    assert len(refusals) >= 7 and all("running" in r or "Go to" in r for r in refusals)
    assert program_text(app) == before and app.document.name == "demo.pnd"
    assert app.controller.mode == "T1" and app.program.file.value == "demo.pnd"
    assert app.controller.program_state == "running"
    press(app.status.stop)
    assert app.controller.program_state == "stopped"
    press(app.program.pause)  # nothing runs
    assert "no program is running" in notes(app, "warning")[-1].body


def test_step_pause_and_start_line(app):
    events = []
    app.controller.on_event(lambda e: events.append((e.kind, e.line)))
    app.program.start_line.value = 6
    press(app.program.step)
    snap = settle(app)
    assert events[0] == ("line-started", 6) and snap.program_state == "paused"
    press(app.program.step)  # the last instruction (WAIT)
    assert settle(app).program_state == "done"
    app.program.start_line.value = 999  # clamped to the program's length
    assert app.program.start_line.value == len(app.document.program.lines)
    app.program.start_line.value = 1
    press(app.program.step)
    snap = settle(app)
    assert snap.program_state == "paused" and app.program.run.label == "Continue"
    assert "‖" in app.program.listing.content
    press(app.program.run)
    assert settle(app).program_state == "done"


def test_program_speed_override(app):
    app.program.speed.value = 50
    assert app.controller.program_override == 0.5
    app.program.speed.value = 500  # forged
    assert app.program.speed.value == 100 and app.controller.program_override == 1.0


def test_pick_upload_edit_programs(app):
    app.program.file.value = "other.pnd"
    assert app.document.name == "other.pnd" and "z" in app.teach.point.options
    for bad in ("../demo.pnd", "/etc/passwd", "nope.pnd"):
        app.program.file.value = bad
        assert app.program.file.value == "other.pnd" and app.document.name == "other.pnd"
    upload(app.program.upload, "../../evil.pnd", b"ROBOT ur5\n")
    assert "not a valid program file name" in notes(app, "warning")[-1].body
    assert not (app.store.root.parent / "evil.pnd").exists()
    upload(app.program.upload, "cell.pnd", b"ROBOT ur5\nPTP J(0,-90,90,-90,-90,0)\n")
    assert app.document.name == "cell.pnd" and (app.store.root / "cell.pnd").exists()
    app.program.text.value = "ROBOT ur5\nPTP J(0, -80, 90, -90, -90, 0)\nBOGUS\n"
    press(app.program.save)
    assert program_text(app).endswith("BOGUS\n")
    assert "syntax" in app.program.listing.content and notes(app)[-1].level == "warning"
    app.program.text.value = "garbage"
    press(app.program.revert)
    assert app.program.text.value == program_text(app)
    app.program.new_name.value = "fresh"
    press(app.program.create)
    assert app.document.name == "fresh.pnd" and (app.store.root / "fresh.pnd").exists()
    assert "fresh.pnd" in app.program.file.options


def test_findings_at_their_lines_and_path_coloured_by_sigma(programs, ur5):
    text = "ROBOT ur5\nPOINT s = J(0, -90, 90, -90, 0, 0)\nPTP s\nPTP J(0, -90, 200, -90, -90, 0)\n"
    (programs / "sing.pnd").write_text(text)
    with running_app(programs, ur5, "sing.pnd", run_loop=False) as a:
        listing = a.program.listing.content
        assert "joint-limit" in listing and "singularity" in listing
        assert "✖" in a.program.summary.content
        bands = a.scene.path_bands
        assert {"danger", "ok"} <= set(bands)
        assert all(tuple(bands[k].colors.tolist()) == PATH_COLORS[k] for k in bands)
    assert sigma_colors(np.array([0.1, 0.03, 0.01]), 0.05, 0.02).tolist() == [
        list(PATH_COLORS["ok"]),
        list(PATH_COLORS["warning"]),
        list(PATH_COLORS["danger"]),
    ]


# ---------------------------------------------------------------- singularity overlay
def test_singularity_overlay_appears_and_clears(app):
    app.status.jog_speed.value = 100
    app.jog.sliders[4].value = 0.0  # wrist_2 to 0: axes 4 and 6 aligned
    snap = settle(app)
    assert snap.severity == "danger" and snap.singularity.kind == "wrist"
    banner = app.status.banner
    assert banner.visible and "WRIST SINGULARITY" in banner.content and "σmin" in banner.content
    assert app.scene.meshes.tint == "danger" and not app.scene.meshes.root_frame.visible
    assert app.scene._arrow.visible and "WRIST" in app.scene._warning_label.text
    app.jog.sliders[4].value = -7.0
    snap = settle(app)
    assert snap.severity == "warning" and app.scene.meshes.tint == "warning"
    assert 'data-severity="warning"' in banner.content
    app.jog.sliders[4].value = -60.0
    snap = settle(app)
    assert snap.severity == "ok" and not banner.visible
    assert app.scene.meshes.tint is None and app.scene.meshes.root_frame.visible
    assert not app.scene._arrow.visible


# ---------------------------------------------------------------- robustness
def test_an_exception_in_a_callback_becomes_a_notification(app, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("simulated fault")

    monkeypatch.setattr(app.controller, "set_joint", broken)
    app.jog.sliders[0].value = 10.0
    n = notes(app, "error")[-1]
    assert "Internal error" in n.title and "simulated fault" in n.body
    monkeypatch.undo()
    app.jog.sliders[0].value = 10.0
    assert math.degrees(settle(app).q[0]) == pytest.approx(10.0)


def test_concurrent_callbacks_share_one_state(programs, ur5):
    with running_app(programs, ur5, "demo.pnd", run_loop=True) as a:
        errors = []

        def jog(i):
            try:
                for k in range(40):
                    a.jog.sliders[i].value = float((k % 10) - 5 + (-90 if i else 0))
            except Exception as exc:  # noqa: BLE001
                errors.append(exc)

        threads = [threading.Thread(target=jog, args=(i,)) for i in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors and not notes(a, "error")
        for _ in range(500):  # the loop thread follows the last values
            if a.controller.joint_target is None:
                break
            threading.Event().wait(0.02)
        assert np.degrees(a.controller.q[:3]) == pytest.approx([4, -86, -86], abs=1e-6)


# ---------------------------------------------------------------- pendant serve
class _Started(Exception):
    pass


def test_serve_binds_loopback_by_default_and_warns_otherwise(tmp_path, monkeypatch, capsys):
    import argparse

    import pendant.web.app as web_app

    (tmp_path / "demo.pnd").write_text(PROGRAM, encoding="utf-8")
    hosts = []

    def fake_server(host, port, **kwargs):
        hosts.append(host)
        raise _Started

    monkeypatch.setattr(web_app.viser, "ViserServer", fake_server)
    args = argparse.Namespace(
        program=str(tmp_path / "demo.pnd"), robot=None, host="127.0.0.1", port=0
    )
    with pytest.raises(_Started):
        web_app.serve_main(args)
    assert hosts == ["127.0.0.1"] and "WARNING" not in capsys.readouterr().err
    args.host = "0.0.0.0"
    with pytest.raises(_Started):
        web_app.serve_main(args)
    err = capsys.readouterr().err
    assert hosts[-1] == "0.0.0.0" and "WARNING" in err and "access token" in err


def test_the_cli_defaults_to_loopback():
    from pendant.cli import build_parser

    args = build_parser().parse_args(["serve"])
    assert args.host == "127.0.0.1" and args.port == 8080 and args.program is None


def test_choose_program(tmp_path):
    from pendant.web.app import DEFAULT_PROGRAM, choose_program

    folder = tmp_path / "programs"
    folder.mkdir()
    # an empty folder: a new program (the checkout's programs/ is only a fallback when the
    # current folder has none)
    assert choose_program(None, cwd=tmp_path) == (folder.resolve(), "untitled.pnd")
    (folder / "b.pnd").write_text("ROBOT ur5\n")
    (folder / "a.pnd").write_text("ROBOT ur5\n")
    assert choose_program(None, cwd=tmp_path) == (folder.resolve(), "a.pnd")
    (folder / DEFAULT_PROGRAM).write_text("ROBOT ur5\n")
    assert choose_program(None, cwd=tmp_path) == (folder.resolve(), DEFAULT_PROGRAM)
    assert choose_program(str(folder / "b.pnd")) == (folder.resolve(), "b.pnd")
