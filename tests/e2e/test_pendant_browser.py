"""The teach pendant in a real browser (headless Chromium, software WebGL): open the page, jog
a joint, teach a point and find it in the program file, run a program to its end, provoke a
singularity and see the overlay in every open browser.

The steps share one server and one browser (module scope) and run in file order.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from .conftest import POLL, PendantServer, open_pendant

PROGRAM = """\
# browser test program
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(10, -85, 90, -90, -90, 0)
PTP a
PTP home
"""
TIMEOUT = 30_000  # [ms] for anything the server does in response
GUI_THROTTLE = 50  # [ms] viser's client sends one GUI message per 50 ms, the latest of them


@pytest.fixture(scope="module")
def server(tmp_path_factory, browser_or_skip):
    folder = tmp_path_factory.mktemp("programs")
    program = folder / "e2e.pnd"
    program.write_text(PROGRAM, encoding="utf-8")
    s = PendantServer(program)
    yield s
    s.stop()


@pytest.fixture(scope="module")
def page(server, chromium):
    p = open_pendant(chromium, server.url)
    yield p
    p.close()


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    """Where the screenshots go: PENDANT_SCREENSHOTS, else a temporary folder."""
    d = os.environ.get("PENDANT_SCREENSHOTS")
    path = Path(d) if d else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


# ---------------------------------------------------------------- helpers
def row(page, label: str):
    """The GUI row (label and input) whose label is exactly `label`."""
    lab = page.locator("label").filter(has_text=re.compile(rf"^{re.escape(label)}$"))
    return lab.first.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")


def slider_value(page, label: str) -> float:
    return float(row(page, label).get_by_role("slider").get_attribute("aria-valuenow"))


def wait_slider(page, label: str, value: float, timeout=TIMEOUT) -> None:
    uuid = (
        page.locator("label")
        .filter(has_text=re.compile(rf"^{re.escape(label)}$"))
        .first.get_attribute("for")
    )
    page.wait_for_function(
        """([uuid, v]) => { const t = document.getElementById(uuid)
                             ?.querySelector('[role=slider]');
                            return t && Math.abs(parseFloat(t.getAttribute('aria-valuenow')) - v)
                                   < 1e-6; }""",
        arg=[uuid, value],
        timeout=timeout,
        polling=POLL,
    )


def scene_node(page, name: str) -> dict | None:
    return page.evaluate(
        """(name) => { const n = window.__viserSceneTree.getState()[name];
        return n ? {visibility: n.visibility, effective: n.effectiveVisibility} : null; }""",
        name,
    )


def open_tab(page, name: str) -> None:
    page.get_by_role("tab", name=name).click()


def click_and_let_it_through(page, button) -> None:
    """Click, then wait in the page until viser's GUI throttle has sent that click: a second
    click within its window would replace the first (``useThrottledMessageSender(50)``), and a
    step button's clicks are steps, not values. A timer of the page set now fires after the
    throttle's, even when software WebGL starves the page."""
    button.click()
    page.evaluate("(ms) => new Promise((done) => setTimeout(done, ms))", GUI_THROTTLE + 10)


def while_enabled(page, until: str, timeout=60_000) -> None:
    """Hold Enable (T1's enabling switch) with the mouse until the page condition `until`
    holds, then release it."""
    b = page.get_by_role("button", name="Enable").bounding_box()
    page.mouse.move(b["x"] + b["width"] / 2, b["y"] + b["height"] / 2)
    page.mouse.down()
    try:
        page.wait_for_function(until, timeout=timeout, polling=POLL)
    finally:
        page.mouse.up()


IDLE = "document.querySelector('#pendant-activity')?.innerText.includes('IDLE')"


# ---------------------------------------------------------------- the session
def test_page_opens_with_the_mode_indicator(page, server, shots):
    assert server.ready_after < 10.0, server.output()
    mode = page.locator("#pendant-mode")
    mode.wait_for(timeout=TIMEOUT)
    assert "T1" in mode.inner_text() and "250 mm/s" in mode.inner_text()
    for tab in ("Jog", "Teach", "Program", "Plots"):
        assert page.get_by_role("tab", name=tab).is_visible()
    assert scene_node(page, "/robot")["visibility"] is True
    page.screenshot(path=str(shots / "e2e_opened.png"))


def test_jog_a_joint_with_plus_and_the_keyboard(page):
    open_tab(page, "Jog")
    plus = row(page, "J1 −/+").get_by_role("button", name="+")
    for _ in range(3):
        click_and_let_it_through(page, plus)  # +1 deg each (the default increment)
    wait_slider(page, "J1 [deg]", 3.0)
    row(page, "Increment").get_by_role("combobox").click()
    page.get_by_role("option", name="0.1 mm | 0.1°").click()
    page.evaluate("() => new Promise((done) => setTimeout(done, 500))")  # the new step
    thumb = row(page, "J1 [deg]").get_by_role("slider")
    thumb.focus()
    for _ in range(5):
        page.keyboard.press("ArrowRight")  # +0.1 deg each: the increment
    wait_slider(page, "J1 [deg]", 3.5)
    # T1: the targets wait for the enabling switch
    page.locator("#pendant-activity").get_by_text("HOLD ENABLE TO MOVE").wait_for(timeout=TIMEOUT)
    while_enabled(page, IDLE)
    wait_slider(page, "J1 [deg]", 3.5)


def test_teach_a_point_into_the_program_file(page, server):
    open_tab(page, "Teach")
    name = row(page, "Point name").locator("input")
    name.fill("e2e_point")
    page.get_by_role("button", name="Teach point").click()
    line = "POINT e2e_point = J(3.5, -90, 90, -90, -90, 0)"
    page.locator("#pendant-points").get_by_text("e2e_point").wait_for(timeout=TIMEOUT)
    text = server.program.read_text(encoding="utf-8")
    assert line in text, text
    assert text.index("POINT a") < text.index(line) < text.index("PTP a")


def test_run_the_program_to_its_end(page, shots):
    open_tab(page, "Program")
    page.get_by_role("button", name="Run").click()
    while_enabled(
        page, "document.querySelector('#pendant-program-state')?.innerText.includes('done')"
    )
    cycle = page.locator("#pendant-cycle-time").inner_text()
    assert re.fullmatch(r"\d+\.\d\d s", cycle), cycle
    open_tab(page, "Plots")
    assert "of motion" in page.locator("#pendant-plots-title").inner_text()
    page.locator(".uplot").first.wait_for(timeout=TIMEOUT)
    page.screenshot(path=str(shots / "e2e_plots.png"))


def test_a_singularity_shows_the_overlay_in_every_browser(page, server, chromium, shots):
    second = open_pendant(chromium, server.url)  # another operator's browser
    try:
        open_tab(page, "Jog")
        box = row(page, "J5 [deg]").locator("input.mantine-NumberInput-input")
        box.fill("0")  # axes 4 and 6 aligned: the UR's wrist singularity
        page.locator("#pendant-activity").get_by_text("HOLD ENABLE").wait_for(timeout=TIMEOUT)
        while_enabled(page, IDLE)
        for p in (page, second):
            banner = p.locator("#pendant-singularity")
            banner.wait_for(timeout=TIMEOUT)
            p.wait_for_function(
                "document.querySelector('#pendant-singularity')?.innerText"
                ".includes('WRIST SINGULARITY')",
                timeout=TIMEOUT,
                polling=POLL,
            )
            assert "σmin" in banner.inner_text()
            p.wait_for_function(
                "window.__viserSceneTree.getState()['/robot_tint']?.visibility === true",
                timeout=TIMEOUT,
                polling=POLL,
            )
            assert scene_node(p, "/robot")["visibility"] is False
            assert scene_node(p, "/singularity/arrow")["visibility"] is not False
        page.wait_for_function(
            "document.querySelector('#pendant-activity')?.innerText.includes('IDLE')",
            timeout=TIMEOUT,
            polling=POLL,
        )
        page.screenshot(path=str(shots / "e2e_singularity.png"))
        box.fill("-60")  # away from it: the overlay clears everywhere
        page.locator("#pendant-activity").get_by_text("HOLD ENABLE").wait_for(timeout=TIMEOUT)
        while_enabled(page, IDLE)
        for p in (page, second):
            p.wait_for_function(
                "!document.querySelector('#pendant-singularity')", timeout=TIMEOUT, polling=POLL
            )
            p.wait_for_function(
                "window.__viserSceneTree.getState()['/robot_tint']?.visibility === false",
                timeout=TIMEOUT,
                polling=POLL,
            )
    finally:
        second.close()
