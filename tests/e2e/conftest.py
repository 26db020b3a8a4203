"""Fixtures of the browser tests: ``pendant serve`` in a subprocess on a free loopback port, and
Debian's chromium driven by Playwright (never ``playwright install``).

The tests run wherever /usr/bin/chromium exists. Without it they are skipped, except under CI
(``CI`` set), where a missing browser is a failure: CI must run them for real.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from tests.support.serve import ServeProcess

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
]
READY_TIMEOUT = 30.0  # [s] for `pendant serve` to print that it is ready
RENDER_TIMEOUT = 120_000  # [ms] software WebGL can starve the first seconds of a page
POLL = 100  # [ms] poll page conditions on a timer: animation frames starve under software GL


def _browser_available() -> str | None:
    """None when the browser tests can run, else why not."""
    if not Path(CHROMIUM).exists():
        return f"{CHROMIUM} is missing (apt-get install -y chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Playwright for Python is not installed (pip install -e '.[test]')"
    return None


@pytest.fixture(scope="session")
def browser_or_skip():
    reason = _browser_available()
    if reason is not None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the browser tests: {reason}")
        pytest.skip(reason)


BROWSER_ENABLE_TIMEOUT = 15.0
"""[s] The enabling switch's deadman of the pendants the browser tests start."""


class PendantServer(ServeProcess):
    """``pendant serve PROGRAM`` on 127.0.0.1 in a subprocess, stopped by its own pid.

    A software-rendered page on a loaded machine delays its hold ticks by seconds: the
    enabling switch's deadman is not what these tests time (a release and a closed page stop
    at once; tests/test_web_enabling.py times the deadman on an injected clock), so it is
    :data:`BROWSER_ENABLE_TIMEOUT` here."""

    def __init__(self, program: Path, *, meshes: str = "collision", robot: str | None = None):
        super().__init__(
            program,
            host="127.0.0.1",
            env={"PENDANT_ENABLE_TIMEOUT": str(BROWSER_ENABLE_TIMEOUT)},
            timeout=READY_TIMEOUT,
            meshes=meshes,
            robot=robot,
        )


@pytest.fixture(scope="module")
def chromium(browser_or_skip):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="pendant-chromium-") as d:
        context = p.chromium.launch_persistent_context(
            d,
            executable_path=CHROMIUM,
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 900},
        )
        try:
            yield context
        finally:
            context.close()


def open_pendant(context, url: str):
    """A new page on the pendant, once the 3D scene has rendered and the GUI responds."""
    page = context.new_page()
    page.goto(url)
    page.wait_for_function(
        "window.__viserTestpoints?.rendererInfo?.render?.triangles > 0",
        timeout=RENDER_TIMEOUT,
        polling=POLL,
    )
    page.get_by_role("button", name="STOP", exact=True).wait_for(timeout=RENDER_TIMEOUT)
    return page
