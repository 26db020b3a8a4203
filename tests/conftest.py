"""Fixtures shared by the test modules: the catalog's robots, a programs folder, a pendant app.

The test kit they build on (a raw websocket client, the app on a loopback server, a load
generator) is in ``tests/support``. Fixtures of the browser tests are in ``tests/e2e``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from pendant import Robot


# ---------------------------------------------------------------- robots
# Session scope: a Robot never changes after loading (tests/test_robot_model.py), so every
# test may share one.
@pytest.fixture(scope="session")
def ur5() -> Robot:
    """Universal Robots' UR5 (6 axes, the UR family's closed-form IK)."""
    return Robot.load("ur5")


@pytest.fixture(scope="session")
def irb120() -> Robot:
    """ABB's IRB 120 (6 axes, spherical wrist)."""
    return Robot.load("irb120")


@pytest.fixture(scope="session")
def rr_planar() -> Robot:
    """The chapter's planar RR arm (two revolute joints)."""
    return Robot.load("rr_planar")


@pytest.fixture(scope="session")
def rtt_cylindrical() -> Robot:
    """The chapter's cylindrical RTT arm (one revolute, two prismatic joints)."""
    return Robot.load("rtt_cylindrical")


# ---------------------------------------------------------------- programs and the app
@pytest.fixture
def programs(request: pytest.FixtureRequest, tmp_path: Path) -> Path:
    """A programs folder holding ``demo.pnd``, whose text is the test module's ``PROGRAM``.

    The folder is ``tmp_path / "programs"``, so that a file the pendant wrongly writes beside
    it (``../evil.pnd``) can be seen.
    """
    folder = tmp_path / "programs"
    folder.mkdir()
    (folder / "demo.pnd").write_text(request.module.PROGRAM, encoding="utf-8")
    return folder


@pytest.fixture
def app(programs: Path, ur5: Robot) -> Iterator:
    """A :class:`~pendant.web.PendantApp` on ``demo.pnd`` of `programs`, its control loop on
    its own thread, on a viser server bound to 127.0.0.1 on a free port; closed afterwards."""
    from tests.support.app import running_app  # imports viser: only for the tests that use it

    with running_app(programs, ur5, "demo.pnd") as a:
        yield a
