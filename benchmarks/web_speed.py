"""Speed of the web pendant, measured from outside like a browser sees it.

    python benchmarks/web_speed.py [--repeat 3]

1. ``pendant serve`` ready: from starting the process to its "ready" line, and to the first
   HTTP answer (UR5 with its visual meshes, as an operator runs it). Bar: <= 1 s (issue #15).
   Timed with the robot's drawing cached (pendant/web/robot_drawing.py), as at every start
   but the first; the first, with an empty cache (the UR5's COLLADA meshes read by
   pendant/web/mesh_files.py), is printed beside. The bytecode of pendant must exist, as for an installed package: with
   ``PYTHONDONTWRITEBYTECODE`` set, every start compiles pendant again (about 0.3 s).
2. Jog: a websocket client (tests.support.wire.RawClient, viser's own protocol) drags the
   first joint's slider at 20 values a second, as the browser does; measured: the robot
   updates sent back per second, the latency from a slider message to the next robot pose
   sent, and the backlog (time from the last slider message until the robot stops at its
   value). Bar: follows at the GUI rate (~20 Hz) with no backlog.
3. Replay: the client clicks Run (AUT mode, 100 %); measured: robot pose updates per second
   received during the run, and wall-clock time against the program's cycle time (real time).
   Bars: >= 50 scene updates per second while the robot moves (issue #15), in real time.
4. In-process cost of one control tick with its scene update while a program runs (headroom
   on this machine). Bar (issue #15): p95 <= 2 ms.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # the test kit, tests.support, on a fresh clone too

PROGRAM = """\
# benchmark program (UR5)
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT p1 = J(30, -70, 100, -120, -90, 0)
POINT p2 = X(450, 380, 250, -60, 0, -180)
POINT p3 = X(550, -200, 250, -120, 0, -180)
POINT p4 = X(650, 100, 250, -90, 0, -180)
PTP home v=50%
PTP p1
LIN p2 v=250mm/s
LIN p3
CIRC p4 p2 v=200mm/s
WAIT 0.2s
PTP home
"""
J1_FRAME = "/shoulder_link"  # the first joint's child frame, under /robot/
ROBOT_PREFIX = "/robot/"


def start_server(program: Path, meshes: str = "visual", cache: Path | None = None):
    import os

    env = dict(os.environ, PENDANT_MESHES=meshes, PYTHONUNBUFFERED="1")
    if cache is not None:
        env["PENDANT_CACHE_DIR"] = str(cache)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendant", "serve", str(program), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    port = None
    for line in proc.stdout:
        m = re.search(r"ready at http://[^:]+:(\d+)/", line)
        if m:
            port = int(m.group(1))
            break
    t_ready = time.perf_counter() - t0
    if port is None:
        proc.kill()
        raise RuntimeError("pendant serve did not start")
    urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).read()
    t_http = time.perf_counter() - t0
    return proc, port, t_ready, t_http


def stop_server(proc) -> None:
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


def bench_ready(program: Path, repeat: int, cache: Path) -> None:
    proc, _, cold_ready, cold_http = start_server(program, cache=cache)  # fills the cache
    stop_server(proc)
    ready, http = [], []
    for _ in range(repeat):
        proc, _, t_ready, t_http = start_server(program, cache=cache)
        ready.append(t_ready)
        http.append(t_http)
        stop_server(proc)
    print(
        f"serve ready:   median {statistics.median(ready):.2f} s, max {max(ready):.2f} s "
        f"(first HTTP answer: median {statistics.median(http):.2f} s) over {repeat} starts "
        f"[bar <= 1 s]; the first start, empty cache: {cold_ready:.2f} s "
        f"(HTTP {cold_http:.2f} s)"
    )


def robot_updates(client, start: int, t0: float, t1: float) -> list[float]:
    return [
        m["_t"]
        for m in client.messages[start:]
        if m.get("type") == "SetOrientationMessage"
        and m.get("name", "").startswith(ROBOT_PREFIX)
        and m["name"].endswith(J1_FRAME)
        and t0 <= m["_t"] <= t1
    ]


def bench_jog(port: int) -> None:
    from tests.support.wire import RawClient

    c = RawClient(port, origin=f"http://127.0.0.1:{port}")
    try:
        c.set_value(c.gui("Mode")["uuid"], "T2")  # T1 moves only with the enabling switch held
        slider = c.gui("J1 [deg]")["uuid"]
        c.set_value(c.gui("Jog speed [%]")["uuid"], 100.0)
        time.sleep(0.5)
        start = len(c.messages)
        sends = []
        values = np.linspace(0.3, 30.0, 100)  # a 5 s drag at 6 deg/s
        next_t = time.perf_counter()
        for v in values:
            sends.append(c.set_value(slider, float(v)))
            next_t += 0.05
            time.sleep(max(0.0, next_t - time.perf_counter()))
        t_last = sends[-1]
        time.sleep(1.5)
        ups = robot_updates(c, start, sends[0], time.perf_counter())
        during = [t for t in ups if t <= t_last]
        if not ups:
            print("jog slider:    no robot pose received (is jogging refused?)")
            return
        rate = len(during) / (t_last - sends[0])
        lat = []
        for t in sends:
            nxt = next((u for u in ups if u > t), None)
            if nxt is not None:
                lat.append(nxt - t)
        settle = (ups[-1] - t_last) if ups else float("nan")
        print(
            f"jog slider:    {len(sends) / (t_last - sends[0]):.1f} slider messages/s -> "
            f"{rate:.1f} robot updates/s; latency slider->robot pose median "
            f"{statistics.median(lat) * 1e3:.0f} ms, p95 {np.percentile(lat, 95) * 1e3:.0f} ms; "
            f"last robot update {settle * 1e3:.0f} ms after the last slider message "
            f"[bar: GUI rate, no backlog]"
        )
    finally:
        c.close()


def bench_replay(port: int) -> None:
    from tests.support.wire import RawClient

    c = RawClient(port, origin=f"http://127.0.0.1:{port}")
    try:
        c.set_value(c.gui("Mode")["uuid"], "AUT")
        c.set_value(c.gui("Program speed [%]")["uuid"], 100.0)
        time.sleep(0.5)
        start = len(c.messages)
        t0 = c.set_value(c.gui("Run")["uuid"], True)
        done = c.wait_for(
            lambda m: (
                m.get("type") == "NotificationShowMessage"
                and m["props"]["title"] in ("Program done", "Program error")
            ),
            timeout=120,
            start=start,
        )
        t1 = done["_t"]
        m = re.search(r"cycle time ([\d.]+) s", done["props"]["body"])
        cycle = float(m.group(1)) if m else float("nan")
        ups = robot_updates(c, start, t0, t1)
        frames = sorted(
            {
                m["_t"]
                for m in c.messages[start:]
                if m.get("type") == "SetOrientationMessage"
                and m.get("name", "").startswith(ROBOT_PREFIX)
                and t0 <= m["_t"] <= t1
            }
        )
        # while the robot moves (a WAIT sends nothing: the robot does not change)
        gaps = np.diff(frames)
        moving = float(np.sum(gaps[gaps < 0.1]))
        moving_rate = int(np.sum(gaps < 0.1)) / moving if moving > 0 else float("nan")
        print(
            f"replay:        {moving_rate:.1f} scene updates/s while the robot moves [bar >= 50/s]"
        )
        print(
            f"replay:        {done['props']['title']}: cycle time {cycle:.2f} s in "
            f"{t1 - t0:.2f} s wall clock (x{(t1 - t0) / cycle:.3f}); "
            f"{len(ups) / (t1 - t0):.1f} robot pose updates/s received "
            f"({len(frames) / (t1 - t0):.1f} websocket frames/s with robot poses) "
            f"[bar >= 30/s, real time]"
        )
    finally:
        c.close()


def bench_tick(program: Path) -> None:
    import viser

    from pendant import Robot
    from pendant.cell.store import ProgramStore
    from pendant.web import PendantApp

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = PendantApp(
        server, Robot.load("ur5"), ProgramStore(program.parent), program.name, run_loop=False
    )
    try:
        app.status.mode.value = "AUT"
        app.settle()
        app.program.run.value = True
        c = app.controller
        times = []
        while c.program_state == "running":
            t = time.perf_counter()
            c.tick(c.period)
            times.append(time.perf_counter() - t)
        from viser.extras import ViserUrdf

        urdf = ViserUrdf(server, Path(app.robot.urdf_path), root_node_name="/viserurdf")
        q = app.robot.home
        t = time.perf_counter()
        for k in range(200):
            urdf.update_cfg(q + 0.001 * k)
        t_urdf = (time.perf_counter() - t) / 200
        t = time.perf_counter()
        for k in range(200):
            app.scene.meshes.set_q(q + 0.001 * k)
        t_ours = (time.perf_counter() - t) / 200
        p95 = np.percentile(times, 95)
        print(
            f"control tick:  p95 {p95 * 1e3:.2f} ms {'PASS' if p95 <= 2e-3 else 'FAIL'} "
            "[bar <= 2 ms]"
        )
        print(
            f"control tick:  median {statistics.median(times) * 1e3:.2f} ms, p95 "
            f"{np.percentile(times, 95) * 1e3:.2f} ms per tick with its scene update "
            f"({len(times)} ticks; robot pose alone {t_ours * 1e3:.2f} ms vs "
            f"ViserUrdf.update_cfg {t_urdf * 1e3:.2f} ms)"
        )
    finally:
        app.close()
        server.stop()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="server starts to time")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="pendant-bench-") as d:
        program = Path(d) / "bench.pnd"
        program.write_text(PROGRAM, encoding="utf-8")
        bench_ready(program, args.repeat, Path(d) / "cache")
        proc, port, _, _ = start_server(program, cache=Path(d) / "cache")
        try:
            bench_jog(port)
            bench_replay(port)
        finally:
            stop_server(proc)
        bench_tick(program)
    return 0


if __name__ == "__main__":
    sys.exit(main())
