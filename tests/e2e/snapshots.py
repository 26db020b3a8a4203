"""Screenshots of the pendant for the README, with the robot's real (visual) meshes.

    python tests/e2e/snapshots.py [--out tests/snapshots]

Writes ``pendant.png`` (the demo program running: path preview coloured by sigma_min, taught
points, TCP trace, the listing with the current line) and ``pendant_singularity.png`` (the
overlay at the UR5's wrist singularity). Uses Debian's chromium like the browser tests.
Not collected by pytest (the file name does not start with test_).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from tests.e2e.conftest import (  # noqa: E402
    CHROMIUM,
    CHROMIUM_ARGS,
    POLL,
    PendantServer,
    open_pendant,
)
from tests.e2e.test_pendant_browser import open_tab, row  # noqa: E402


def hide_software_rendering_notice(page) -> None:
    """viser's notice that WebGL runs in software: true here (headless), not for operators."""
    page.evaluate("""() => document.querySelectorAll('.mantine-Notification-root').forEach(
        n => { if (n.innerText.includes('Software WebGL')) n.style.display = 'none'; })""")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--out", default=str(HERE.parent / "snapshots"))
    ap.add_argument("--program", default=str(HERE.parent.parent / "programs" / "demo_ur5.pnd"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="pendant-snap-") as d:
        program = Path(d) / Path(args.program).name  # a copy: the run must not change it
        shutil.copy(args.program, program)
        server = PendantServer(program, meshes="visual")
        try:
            with sync_playwright() as p:
                ctx = p.chromium.launch_persistent_context(
                    str(Path(d) / "profile"),
                    executable_path=CHROMIUM,
                    headless=True,
                    args=CHROMIUM_ARGS,
                    viewport={"width": 1440, "height": 900},
                )
                page = open_pendant(ctx, server.url)
                time.sleep(2)
                open_tab(page, "Program")
                speed = row(page, "Program speed [%]").locator("input.mantine-NumberInput-input")
                speed.fill("35")  # slow enough to catch it in the middle of the circle
                time.sleep(0.5)
                page.get_by_role("button", name="Run").click()
                # into the circle (line 31 of the demo): the rectangle's trace is drawn
                page.wait_for_function(
                    "document.querySelector('#pendant-program-state')?.innerText"
                    ".includes('line 31')",
                    timeout=60_000,
                    polling=POLL,
                )
                time.sleep(2.5)
                hide_software_rendering_notice(page)
                page.screenshot(path=str(out / "pendant.png"))
                page.get_by_role("button", name="STOP", exact=True).click()
                open_tab(page, "Jog")
                box = row(page, "J5 [deg]").locator("input.mantine-NumberInput-input")
                box.fill("-3")
                page.locator("#pendant-singularity").wait_for(timeout=30_000)
                page.wait_for_function(
                    "document.querySelector('#pendant-activity')?.innerText.includes('IDLE')",
                    timeout=30_000,
                    polling=POLL,
                )
                time.sleep(1.5)
                hide_software_rendering_notice(page)
                page.screenshot(path=str(out / "pendant_singularity.png"))
                ctx.close()
        finally:
            server.stop()
    print(f"wrote {out / 'pendant.png'} and {out / 'pendant_singularity.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
