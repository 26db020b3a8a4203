"""The web pendant under load, measured from outside: ``pendant serve`` in its own process,
browsers played by raw websocket clients (:class:`tests.support.load.Load`, the load of
``tests/test_web_load.py`` made larger).

    python benchmarks/web_load.py [--reversals 150] [--rate 20] [--meshes visual|collision]
                                  [--seed 6]

Two runs, each against a fresh server: one well-behaved client alone (the probe: it drags
the first joint's slider back and forth at the GUI rate, 20 messages a second, reversing once
the robot has answered the previous reversal), then ten at once (the probe; three clients
dragging the other joints with values in and beyond the limits, NaN and wrong types; two
holding Cartesian jog buttons; one teaching points with valid and invalid names; one running
and stopping the program; one sending garbage and reconnecting when dropped; one watching).
Each run is a fixed amount of work, not a time: the probe measures --reversals reversals
(outside program runs); with ten clients, one program run, four teaches and one garbage
frame per 13 reversals (the test's proportions).

Printed for each run: the jog latency of the probe (from a slider message reversing the drag
to the first robot pose received that moves the joint the new way; reversals during a
program run are left out: jogging is refused then; one unanswered within 2 s counts as 2 s)
as median / p95 / max, the messages per second the clients sent and the frames per second
the server sent them, the server's resident memory and threads before, after a warm-up and
at the end, and how often the garbage client was dropped. Bars: p95 under 100 ms with ten
clients; memory flat after the warm-up.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # the test kit, tests.support, on a fresh clone too

from web_speed import start_server, stop_server  # noqa: E402

from pendant import Robot  # noqa: E402
from pendant.language import parse_program  # noqa: E402
from tests.support.load import LOAD_ROLES, Load, Workload  # noqa: E402
from tests.support.procfs import rss_bytes, thread_count  # noqa: E402

PROGRAM = """\
# load benchmark program (UR5)
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(0, -75, 75, -90, -90, 0)
PTP a v=30%
PTP home v=30%
"""
PROBE_FRAME = "/robot/base_link/shoulder_link"  # turned by the UR5's first joint, about z
WARM_UP = 5.0  # [s]


def server_memory(pid: int) -> str:
    return f"{rss_bytes(pid) / 2**20:.0f} MiB, {thread_count(pid)} threads"


def run(roles, work: Workload, *, meshes: str, seed: int, rate: float, labels: list[str]) -> None:
    with tempfile.TemporaryDirectory(prefix="pendant-load-") as d:
        program = Path(d) / "load.pnd"
        program.write_text(PROGRAM, encoding="utf-8")
        proc, port, _, _ = start_server(program, meshes)
        # the server prints what it refuses: keep reading its output, or it would block
        server_log: list[str] = []
        threading.Thread(target=lambda: server_log.extend(proc.stdout), daemon=True).start()
        load = Load(port, labels, probe_frame=PROBE_FRAME, roles=roles, seed=seed, rate=rate)
        try:
            load.connect()
            time.sleep(1.0)
            before = server_memory(proc.pid)
            marks = {}

            def warm_up_mark():
                time.sleep(WARM_UP)
                marks["warm"] = server_memory(proc.pid)

            t = threading.Thread(target=warm_up_mark, daemon=True)
            t.start()
            report = load.run(work)
            after = server_memory(proc.pid)
            t.join(timeout=1.0)
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).read()
            alive = proc.poll() is None
            median, p95, worst, n = report.latency_stats()
            missed = report.unanswered()
            program_ok = not parse_program(program.read_text(encoding="utf-8")).errors
        finally:
            load.close()
            stop_server(proc)
    name = f"{len(roles)} client{'s' if len(roles) > 1 else ''}"
    print(
        f"{name:>10}: jog latency median {median * 1e3:.0f} ms, p95 {p95 * 1e3:.0f} ms, "
        f"max {worst * 1e3:.0f} ms over {n} reversals ({missed} unanswered); "
        f"{report.messages_per_second():.0f} messages/s from the clients, "
        f"{report.frames_per_second():.0f} frames/s to them ({report.duration:.0f} s)"
    )
    print(
        f"{'':>10}  server: {before} before, {marks.get('warm', '?')} after {WARM_UP:.0f} s, "
        f"{after} at the end; garbage client dropped {report.reconnects} times; "
        f"{len(report.runs)} program runs, {len(report.taught)} points taught; "
        f"server alive {alive}, program file parses {program_ok}, "
        f"{sum('Traceback' in line for line in server_log)} tracebacks in its log "
        f"({sum('connection handler failed' in line for line in server_log)} of them a "
        "dropped connection); "
        f"client errors {report.errors or 'none'}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument(
        "--reversals", type=int, default=150, help="slider reversals the probe measures"
    )
    ap.add_argument(
        "--rate",
        type=float,
        default=20.0,
        help="messages per second of each dragging client (a browser: 20)",
    )
    ap.add_argument("--meshes", choices=("visual", "collision"), default="visual")
    ap.add_argument("--seed", type=int, default=6)
    args = ap.parse_args(argv)
    labels = [f"{n} [deg]" for n in Robot.load("ur5").joint_names]
    n = args.reversals
    work = Workload(
        reversals=n,
        runs=max(1, n // 13),
        teaches=4 * max(1, n // 13),
        garbage_frames=max(1, n // 13),
        timeout=max(120.0, n * 2.0),
    )
    for roles in (("probe",), LOAD_ROLES):
        run(roles, work, meshes=args.meshes, seed=args.seed, rate=args.rate, labels=labels)
    return 0


if __name__ == "__main__":
    sys.exit(main())
