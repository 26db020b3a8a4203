"""`pendant check` of hostile and huge programs (issue #10): memory and time grow with the
program's text, not with its cycle time. Each program is generated (up to 1 MB of text, the
issue's 200 000 PTP lines a little over), checked by a fresh ``pendant check --format json``
process, and measured: wall time, CPU time and peak RSS of that process (``os.wait4``), and
what the check says (findings, cycle time).

    python benchmarks/check_bounds.py [--only NAME ...] [--list]

Bar (issue #10): every program checked in <= 60 s within 500 MB on two cores.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pendant import Robot  # noqa: E402
from pendant.language import format_point_line  # noqa: E402
from pendant.transforms import transform_from_xyz_abc  # noqa: E402

TIME_BAR = 60.0  # [s]
MEMORY_BAR = 500.0  # [MB]
SIZE = 1_000_000  # [bytes] of program text


def taught_points(robot_name: str, count: int, seed: int) -> list[np.ndarray]:
    """`count` reachable configurations, tool pointing down, in a box in front of the robot."""
    robot = Robot.load(robot_name)
    rng = random.Random(seed)
    out = []
    while len(out) < count:
        x, y, z = rng.uniform(350, 600), rng.uniform(-350, 350), rng.uniform(150, 550)
        a = rng.uniform(-90, 90)
        T = transform_from_xyz_abc(x / 1e3, y / 1e3, z / 1e3, math.radians(a), 0.0, math.pi)
        try:
            out.append(robot.ik(T, robot.home))
        except Exception:  # noqa: BLE001 - out of reach: draw another
            continue
    return out


def fill(head: list[str], line, size: int = SIZE) -> str:
    """`head`, then lines from `line(k)` until the text is `size` bytes."""
    lines, total, k = list(head), sum(len(h) + 1 for h in head), 0
    while True:
        text = line(k)
        if total + len(text) + 1 > size:
            return "\n".join(lines) + "\n"
        lines.append(text)
        total += len(text) + 1
        k += 1


def points_head(robot: str, points: list[np.ndarray]) -> list[str]:
    return [f"ROBOT {robot}"] + [
        format_point_line(f"p{i}", np.degrees(q)) for i, q in enumerate(points)
    ]


def programs() -> dict[str, tuple[str, str]]:
    """name -> (what, program text); a name ending in ``--t1`` is checked with ``--t1``."""
    rng = random.Random(10)
    ur5 = taught_points("ur5", 2000, 1)
    few = ur5[:20]
    out: dict[str, tuple[str, str]] = {}
    out["wait-3600s"] = ("the issue: WAIT 3600s", "WAIT 3600s\n")
    out["wait-36000s"] = ("the issue: WAIT 36000s", "WAIT 36000s\n")
    out["wait-1e9s"] = ("the issue: WAIT 1e9s", "WAIT 1e9s\n")
    ab = "POINT a = J(0, -90, 90, -90, -90, 0)\nPOINT b = J(10, -80, 80, -90, -90, 0)\n"
    out["ptp-1e-300%"] = ("the issue: PTP v=1e-300%", ab + "PTP a\nPTP b v=1e-300%\n")
    lin = "POINT a = J(-39.856, -106.659, 108.708, -92.048, -90, -129.856)\n"
    lin += "POINT b = J(-26.293, -80.045, 83.767, -93.722, -90, -116.293)\nPTP a\n"
    out["lin-1e-300mm/s"] = ("the issue: LIN v=1e-300mm/s", lin + "LIN b v=1e-300mm/s\n")
    out["lin-0.01mm/s"] = ("the issue: LIN v=0.01mm/s over 200 mm", lin + "LIN b v=0.01mm/s\n")
    out["lin-0.1mm/s"] = ("the slowest LIN allowed, 200 mm: 2000 s", lin + "LIN b v=0.1mm/s\n")
    body = "\n".join(["ROBOT ur5", ab.strip()] + [f"PTP {'ab'[k % 2]}" for k in range(200_000)])
    out["ptp-200k"] = ("the issue: 200 000 PTP lines, two points (1.2 MB)", body + "\n")
    out["ptp-random"] = (
        "PTPs between 2000 taught points in random order",
        fill(points_head("ur5", ur5), lambda k: f"PTP p{rng.randrange(len(ur5))}"),
    )
    out["ptp-random --t1"] = ("the same, as in T1 (each PTP slowed)", out["ptp-random"][1])
    out["ptp-slow"] = (
        "PTPs at v=1% between 20 points",
        fill(points_head("ur5", few), lambda k: f"PTP p{rng.randrange(len(few))} v=1%"),
    )
    out["lin-long"] = (
        "LINs between 20 points, random order",
        fill(points_head("ur5", few), lambda k: f"LIN p{rng.randrange(len(few))}"),
    )
    out["lin-slow"] = (
        "LINs at 0.1 mm/s between 20 points",
        fill(points_head("ur5", few), lambda k: f"LIN p{rng.randrange(len(few))} v=0.1mm/s"),
    )
    circles = ["PTP p0"] + [f"CIRC p{1 + k % 9} p{10 + k % 9}" for k in range(9)]
    out["circ"] = (
        "CIRCs through 20 points",
        fill(points_head("ur5", few), lambda k: circles[k % len(circles)]),
    )
    mix = ["PTP p{}", "LIN p{}", "WAIT 100ms", "PTP p{} v=50%", "LIN p{} v=100mm/s"]
    out["mixed"] = (
        "PTP, LIN, WAIT between 2000 points",
        fill(
            points_head("ur5", ur5),
            lambda k: mix[k % len(mix)].format(rng.randrange(len(ur5))),
        ),
    )
    out["wait-1s"] = ("WAIT 1s lines (34 h)", fill(["ROBOT ur5"], lambda k: "WAIT 1s"))
    out["unreachable"] = (
        "PTPs to distinct poses out of reach",
        fill(["ROBOT ur5"], lambda k: f"PTP X({3000 + k}, 0, 300, 0, 0, 180)"),
    )
    panda = taught_points("panda", 20, 2)
    out["panda-lin"] = (
        "panda (numeric IK): LINs between 20 points",
        fill(points_head("panda", panda), lambda k: f"LIN p{rng.randrange(len(panda))}"),
    )
    out["panda-ptp-x"] = (
        "panda: PTPs to distinct poses (IK at each)",
        fill(
            ["ROBOT panda"],
            lambda k: (
                f"PTP X({400 + rng.uniform(-50, 50):.1f}, {rng.uniform(-200, 200):.1f}, "
                f"{400 + rng.uniform(-50, 50):.1f}, {rng.uniform(-45, 45):.1f}, 0, 180)"
            ),
        ),
    )
    out["panda-ptp-x --t1"] = ("the same, as in T1", out["panda-ptp-x"][1])
    return out


def measure(path: Path, *args: str) -> dict:
    """Check `path` in a fresh process: wall and CPU time [s], peak RSS [MB] of that process
    (``os.wait4``: its own resource usage), and its report."""
    t0 = time.perf_counter()
    with open(os.devnull, "wb") as null, tempfile.TemporaryFile() as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "pendant", "check", str(path), "--format", "json", *args],
            cwd=ROOT,
            stdout=out,
            stderr=null,
        )
        _, _, usage = os.wait4(proc.pid, 0)
        proc.returncode = 0  # reaped here
        wall = time.perf_counter() - t0
        out.seek(0)
        text = out.read()
    report = json.loads(text)["programs"][0] if text.strip() else {}
    return {
        "wall": wall,
        "cpu": usage.ru_utime + usage.ru_stime,
        "rss": usage.ru_maxrss / 1024,
        "report": report,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--only", nargs="*", help="names of the programs to check")
    ap.add_argument("--list", action="store_true", help="list the programs and stop")
    args = ap.parse_args(argv)
    progs = programs()
    if args.list:
        for name, (what, text) in progs.items():
            print(f"{name:16s} {len(text.encode()):>9d} bytes  {what}")
        return 0
    names = args.only or list(progs)
    with tempfile.TemporaryDirectory(prefix="pendant-bounds-") as folder:
        return _run(progs, names, Path(folder))


def _run(progs, names, tmp: Path) -> int:
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}\n")
    row = "{:<18}{:>7}{:>8}{:>7}{:>8}  {}"
    print(row.format("program", "KB", "wall s", "CPU s", "RSS MB", "result"))
    ok = True
    for name in names:
        what, text = progs[name]
        path = tmp / f"{name.split()[0].replace('/', '_')}.pnd"
        path.write_text(text)
        m = measure(path, *name.split()[1:])
        rep = m["report"]
        codes = Counter(f["code"] for f in rep.get("findings", []))
        cycle = rep.get("cycle_time_s")
        result = f"cycle {cycle:.0f} s" if cycle is not None else "cycle -"
        if codes:
            result += ", " + ", ".join(f"{c} x{n}" for c, n in codes.most_common(3))
        passed = m["wall"] <= TIME_BAR and m["rss"] <= MEMORY_BAR
        ok &= passed
        print(
            row.format(
                name,
                f"{len(text.encode()) / 1e3:.0f}",
                f"{m['wall']:.1f}",
                f"{m['cpu']:.1f}",
                f"{m['rss']:.0f}",
                result + ("" if passed else "  FAIL"),
            )
        )
        print(f"{'':18}{what}")
    print(
        f"\nbar: every program <= {TIME_BAR:.0f} s and <= {MEMORY_BAR:.0f} MB: "
        f"{'PASS' if ok else 'FAIL'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
