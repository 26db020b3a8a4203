"""The T1 enabling switch, headless: the controller on an injected clock, stepped with
``Controller.tick``. In T1 the program, Go to, joint jogs and Cartesian increments advance only
while the switch is held; a release (or no tick for ENABLE_TIMEOUT, or the holder gone) pauses
the program and stops every other motion at the next tick; T2 and AUT do not need it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendant.cell.controller import ENABLE_TIMEOUT, Controller
from pendant.language import parse_program

PROGRAM = """\
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(30, -80, 80, -90, -90, 0)
PTP a v=100%
PTP home v=100%
"""
DT = 0.02  # [s] one control period


class Clock:
    """A monotonic clock that moves only when told."""

    def __init__(self):
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def clock():
    return Clock()


@pytest.fixture
def c(ur5, clock):
    return Controller(ur5, parse_program(PROGRAM), period=DT, clock=clock)


def tick(c: Controller, clock: Clock, n: int = 1):
    """`n` control periods of the clock and the controller."""
    snap = None
    for _ in range(n):
        clock.t += DT
        snap = c.tick(DT)
    return snap


def hold(c: Controller, clock: Clock, n: int, holder="browser-1"):
    """Hold the switch for `n` periods, a hold tick every 0.1 s as the browser sends them."""
    snap = None
    for k in range(n):
        if k % 5 == 0:
            c.enable_hold(holder)
        snap = tick(c, clock)
    return snap


def test_in_t1_a_program_waits_for_the_switch_then_moves_and_pauses_on_release(c, clock):
    notices = []
    c.on_notice(notices.append)
    q0 = c.q
    c.run()
    snap = tick(c, clock, 10)
    assert np.array_equal(c.q, q0) and snap.waiting and snap.program_state == "running"
    assert c.program_time == 0.0
    snap = hold(c, clock, 10)
    assert not np.array_equal(c.q, q0) and snap.enabled and not snap.waiting
    assert c.program_time == pytest.approx(10 * DT)
    c.enable_release("browser-1")
    q1 = c.q
    snap = tick(c, clock)  # the next tick: stopped, the program paused
    assert np.array_equal(c.q, q1) and snap.program_state == "paused"
    assert any("paused" in n.title.lower() for n in notices)
    clock.t += 0.5  # pressed again, a moment later
    hold(c, clock, 5)  # the switch alone does not resume it
    assert c.enabled
    assert np.array_equal(c.q, q1) and c.program_state == "paused"
    c.run()  # Continue (while held): it goes on
    hold(c, clock, 5)
    assert c.program_state == "running" and not np.array_equal(c.q, q1)


def test_without_hold_ticks_the_switch_lapses_within_one_period_after_the_timeout(c, clock):
    c.run()
    c.enable_hold("browser-1")
    t_last = clock.t
    moving_until = None
    for _ in range(100):
        q = c.q
        tick(c, clock)
        if not np.array_equal(c.q, q):
            moving_until = clock.t
    assert c.program_state == "paused"
    assert ENABLE_TIMEOUT - DT <= moving_until - t_last <= ENABLE_TIMEOUT + DT


def test_a_late_tick_after_the_release_does_not_enable_again(c, clock):
    c.run()
    hold(c, clock, 3)
    c.enable_release("browser-1")
    c.enable_hold("browser-1")  # sent before the release, handled after it
    snap = tick(c, clock)
    assert not snap.enabled and c.program_state == "paused"
    clock.t += 0.5  # a new press, later: enables again
    c.enable_hold("browser-1")
    assert c.enabled


def test_the_holder_disconnecting_releases_the_switch(c, clock):
    c.run()
    hold(c, clock, 3)
    c.holder_gone("browser-2")  # another browser: the switch stays held
    assert c.enabled
    c.holder_gone("browser-1")
    q = c.q
    tick(c, clock)
    assert np.array_equal(c.q, q) and c.program_state == "paused"


@pytest.mark.parametrize("motion", ["joint", "goto", "increment"])
def test_manual_motion_waits_for_the_switch_and_stops_on_release(c, clock, ur5, motion):
    q0 = c.q
    if motion == "joint":
        c.set_joint(0, math.radians(20))
    elif motion == "goto":
        c.goto(np.radians([30, -80, 80, -90, -90, 0]), "a")
    else:
        c.jog_increment("Z", 1, "base", distance=0.05, angle=0.0)
    snap = tick(c, clock, 5)
    assert np.array_equal(c.q, q0) and snap.waiting
    hold(c, clock, 10)
    q1 = c.q
    assert not np.array_equal(q1, q0)
    c.enable_release("browser-1")
    tick(c, clock)
    q2 = c.q
    clock.t += 0.5
    hold(c, clock, 10)  # held again: the stopped motion does not come back by itself
    assert np.array_equal(c.q, q2)
    assert c.joint_target is None and not c.goto_active
    assert np.max(np.abs(q2 - q1)) < 0.05  # at most one period's motion after the release


def test_a_held_cartesian_jog_is_its_own_hold_to_run_control(c, clock, ur5):
    p0 = ur5.fk(c.q)[:3, 3]
    for _ in range(10):
        c.jog_hold("Z", 1, "base")
        tick(c, clock)
    assert ur5.fk(c.q)[2, 3] > p0[2] + 0.01
    clock.t += 0.5  # no tick: the jog's own deadman stops it
    q = c.q
    tick(c, clock, 3)
    assert np.array_equal(c.q, q)


@pytest.mark.parametrize("mode", ["T2", "AUT"])
def test_t2_and_aut_need_no_switch(c, clock, mode):
    c.set_mode(mode)
    q0 = c.q
    c.run()
    snap = tick(c, clock, 10)
    assert not np.array_equal(c.q, q0) and not snap.waiting


def test_the_switch_held_before_the_request_lets_it_move_at_once(c, clock):
    c.enable_hold("browser-1")
    c.set_joint(0, math.radians(5))
    q0 = c.q
    tick(c, clock)
    assert not np.array_equal(c.q, q0)


# ---------------------------------------------------------------- the pendant's controls
def _hold(button):
    """What a browser sends while a button is held: one hold tick."""
    from viser import GuiEvent

    for cbs in button._impl.hold_cbs_from_freq.values():
        for cb in cbs:
            cb(GuiEvent(client=None, client_id=None, target=button))


def test_the_enable_button_is_the_switch_shown_in_t1_only(programs, ur5):
    from tests.support.app import running_app

    (programs / "demo.pnd").write_text(PROGRAM, encoding="utf-8")
    with running_app(programs, ur5, "demo.pnd", run_loop=False, enabling_switch=True) as app:
        c, enable = app.controller, app.status.enable
        assert enable.visible and enable.label == "Enable"
        app.program.run.value = True  # Run, without the switch
        snap = c.tick(DT)
        assert snap.waiting and np.array_equal(c.q, ur5.home)
        app.status.update(snap, force=True)
        assert "HOLD ENABLE TO MOVE" in app.status.mode_html.content
        _hold(enable)
        for _ in range(3):
            snap = c.tick(DT)
        assert snap.enabled and not np.array_equal(c.q, ur5.home)
        enable.value = True  # the click a release sends
        assert c.tick(DT).program_state == "paused"
        c.stop()
        app.status.mode.value = "T2"
        app.status.update(c.tick(DT), force=True)
        assert not enable.visible


def test_the_sliders_step_by_the_increment(programs, ur5):
    from tests.support.app import running_app

    with running_app(programs, ur5, "demo.pnd", run_loop=False) as app:
        jog = app.jog
        assert all(s.step == 1.0 for s in jog.sliders)  # the default increment, 1 mm | 1°
        jog.increment.value = "10 mm | 10°"
        assert all(s.step == 10.0 for s in jog.sliders)
        jog.increment.value = "0.1 mm | 0.1°"
        assert all(s.step == 0.1 for s in jog.sliders)
        assert all(s.precision >= 1 for s in jog.sliders)


def test_the_deadman_can_be_set_for_slow_browsers_and_bad_values_are_refused():
    from pendant.cell.controller import ENABLE_TIMEOUT_RANGE
    from pendant.errors import PendantError
    from pendant.web.app import enable_timeout_from

    assert enable_timeout_from({}) == ENABLE_TIMEOUT
    assert enable_timeout_from({"PENDANT_ENABLE_TIMEOUT": " 2.5 "}) == 2.5
    lo, hi = ENABLE_TIMEOUT_RANGE
    assert enable_timeout_from({"PENDANT_ENABLE_TIMEOUT": str(hi)}) == hi
    for bad in ("0", "-1", "nan", "inf", "1e9", "one", str(lo / 2)):
        with pytest.raises(PendantError, match="PENDANT_ENABLE_TIMEOUT"):
            enable_timeout_from({"PENDANT_ENABLE_TIMEOUT": bad})


def test_the_deadman_follows_the_controllers_timeout(ur5):
    t = [0.0]
    c = Controller(ur5, parse_program("POINT a = J(0, -90, 90, -90, -90, 0)\n"), clock=lambda: t[0])
    c.enable_timeout = 5.0
    c.enable_hold("browser")
    t[0] = 4.9
    assert c.enabled
    t[0] = 5.1
    assert not c.enabled
