"""`pendant check` speed (issue #4) on a generated 100-instruction UR5 program: mixed PTP,
LIN, CIRC and WAIT between reachable taught points (joint values, tool pointing down, in a
box in front of the robot), clean by construction (the script asserts it).

Measured, as medians of --repeat runs:

* start-up: a fresh process running ``pendant check`` on a program with nothing to plan
  (interpreter start, imports, argument parsing, robot load, report), beside a bare
  ``python -c pass``;
* the check of the 100-instruction program beyond start-up: in-process, the work after
  start-up (read, parse, plan every motion with every check, report), and as the difference
  of paired command runs on it and on the empty program (the same, with more noise);
* the same program in a cell of 10 objects (a table under the arm, nine boxes around the
  work space; every motion swept against it, and its smallest clearance sought within 1 mm),
  in-process, alternated with the program alone: with the collision model built each time
  (``CollisionModel.cache_clear()``: as one ``pendant check`` process does), and with it
  kept (as the web pendant plans again on every edit);
* many programs at once: --programs of them (different seeds) in parallel processes, one
  per core (as ``pendant check A B C ...`` does), beside one after the other.

    python benchmarks/check_speed.py [--repeat 7] [--programs 16] [--profile]

Bars (issue #4): start-up < 1 s; the 100-instruction check <= 200 ms beyond start-up.
Bar (issue #12): in the 10-object cell, the model built, at most twice the check without it.
Measured on the 2-core development machine (--repeat 5, medians): 129 ms alone, 197 ms in
the cell with the model built (1.53x; 2.12x before the sweep was made cheaper), 184 ms with it
kept (1.43x); 1.55-1.62x built when the machine is busy. After issue #15 made the check
without a cell faster (80 ms), 2.0x; with the sweep's tighter speed bounds (--repeat 7,
medians of seven runs alternated with main's): 74 ms alone, 131 ms built (1.75x), 1.53x kept.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pendant import Robot  # noqa: E402
from pendant.check import (  # noqa: E402
    ProgramReport,
    check_program,
    check_programs,
    format_text,
)
from pendant.execution import plan_program  # noqa: E402
from pendant.language import format_point_line, load_program  # noqa: E402
from pendant.transforms import transform_from_xyz_abc  # noqa: E402
from pendant.workcell.collision import CollisionModel  # noqa: E402

STARTUP_BAR = 1.0  # [s]
CHECK_BAR = 0.200  # [s]
CELL_BAR = 2.0  # the check in a 10-object cell, over the check without it
STARTUP_TARGET = 0.250  # [s] issue #15
CHECK_TARGET = 0.080  # [s] issue #15
PATTERN = ["PTP", "LIN", "CIRC", "PTP", "WAIT", "LIN", "PTP", "CIRC", "LIN", "WAIT"]


def make_program(seed: int, instructions: int = 100) -> str:
    """A clean UR5 program of `instructions` statements (40 % PTP ... see PATTERN) between
    ten points taught by IK in a box in front of the robot, tool down; each CIRC goes
    through an auxiliary point taught a quarter of the chord off the straight line."""
    robot = Robot.load("ur5")
    rng = random.Random(seed)

    def teach(x, y, z, a, seed_q):
        T = transform_from_xyz_abc(x / 1e3, y / 1e3, z / 1e3, math.radians(a), 0.0, math.pi)
        return robot.ik(T, seed_q)

    poses, points = {}, {}
    while len(points) < 10:
        pose = (
            rng.uniform(380, 560),
            rng.uniform(-220, 220),
            rng.uniform(180, 420),
            rng.uniform(-30, 30),
        )
        name = f"p{len(points)}"
        poses[name] = pose
        points[name] = teach(*pose, robot.home)
    body, current, n_aux = [], None, 0
    for k in range(instructions):
        kind = PATTERN[k % len(PATTERN)] if current else "PTP"
        if kind == "WAIT":
            body.append("WAIT 100ms")
            continue
        target = rng.choice([n for n in poses if not n.startswith("c") and n != current])
        if kind == "CIRC":
            (x0, y0, z0, a0), (x1, y1, z1, a1) = poses[current], poses[target]
            dx, dy = x1 - x0, y1 - y0
            aux = f"c{n_aux}"
            n_aux += 1
            # a quarter of the chord to the left of its midpoint: a shallow arc
            poses[aux] = (
                (x0 + x1) / 2 - dy / 4,
                (y0 + y1) / 2 + dx / 4,
                (z0 + z1) / 2,
                (a0 + a1) / 2,
            )
            points[aux] = teach(*poses[aux], points[current])
            body.append(f"CIRC {aux} {target} v=200mm/s")
        elif kind == "LIN":
            body.append(f"LIN {target} v=300mm/s")
        else:
            body.append(f"PTP {target} v=80%")
        current = target
    head = [f"# generated by benchmarks/check_speed.py (seed {seed})", "ROBOT ur5"]
    head += [format_point_line(n, np.degrees(q)) for n, q in points.items()]
    return "\n".join(head + body) + "\n"


def site_import_hooks() -> list[str]:
    """The .pth files of site-packages that import a module at every start (as a sandbox's
    ``_sandboxing_egress_ca.pth`` imports certifi): start-up a user's machine does not pay."""
    import site

    found = []
    for folder in site.getsitepackages():
        for pth in sorted(Path(folder).glob("*.pth")):
            try:
                lines = pth.read_text(errors="replace").splitlines()
            except OSError:
                continue
            if any(line.startswith("import ") for line in lines) and "editable" not in pth.name:
                found.append(pth.name)
    return found


def median_wall(cmd, repeat) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(
            cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False
        )
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def in_process(path: Path, robot, repeat: int, *, fresh: bool = False) -> float:
    """Median time [s] of what a check does after start-up: read, parse, plan (as ``pendant
    check`` plans: each motion's samples dropped once checked), report. `fresh`: each time
    with the collision models forgotten, as in a new process (the cell's model built again,
    the robot's meshes loaded again)."""
    times = []
    for _ in range(repeat):
        if fresh:
            CollisionModel.cache_clear()
        t0 = time.perf_counter()
        plan = plan_program(load_program(path), robot, keep_samples=False)
        format_text([ProgramReport(str(path), "ur5", plan.findings, plan.cycle_time)])
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeat", type=int, default=7, help="runs per measurement (median)")
    ap.add_argument("--programs", type=int, default=16, help="programs checked at once")
    ap.add_argument("--profile", action="store_true", help="cProfile the in-process check")
    args = ap.parse_args(argv)

    tmp = Path(tempfile.mkdtemp(prefix="pendant-bench-"))
    bench = tmp / "bench100.pnd"
    bench.write_text(make_program(4))
    empty = tmp / "empty.pnd"
    empty.write_text("ROBOT ur5\n")
    report = check_program(bench)
    n_statements = sum(
        1
        for ln in bench.read_text().splitlines()
        if ln.split()[0] in ("PTP", "LIN", "CIRC", "WAIT")
    )
    assert report.ok and not report.findings, report.findings
    assert n_statements == 100
    counts = {
        k: sum(ln.startswith(k) for ln in bench.read_text().splitlines())
        for k in ("PTP", "LIN", "CIRC", "WAIT")
    }
    mix = ", ".join(f"{v} {k}" for k, v in counts.items())
    print(
        f"program: {n_statements} instructions on UR5 ({mix}), "
        f"cycle time {report.cycle_time_s:.1f} s = {report.cycle_time_s / 0.004:.0f} "
        f"control periods; clean"
    )
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}\n")

    py = sys.executable
    bare = median_wall([py, "-c", "pass"], args.repeat)
    no_site = median_wall([py, "-S", "-c", "pass"], args.repeat)
    startup = median_wall([py, "-m", "pendant", "check", str(empty)], args.repeat)
    # beyond start-up, two ways: in-process, exactly the work after it (read, parse, plan,
    # report; the robot loaded), and as the difference of paired command runs (noisier)
    robot = Robot.load("ur5")
    beyond = in_process(bench, robot, args.repeat)
    # the same program in a cell of 10 objects (a table under the arm, nine boxes around the
    # work space, as in benchmarks/collision_speed.py): every motion swept against it
    cell = tmp / "cell10.toml"
    boxes = [
        (-450, 450, 200),
        (-450, -450, 200),
        (-550, 0, 500),
        (100, 650, 150),
        (100, -650, 150),
        (850, 400, 100),
        (850, -400, 100),
        (900, 0, 600),
        (0, 0, 1300),
    ]
    cell.write_text(
        'margin = 10\n[[object]]\nname = "table"\nshape = "box"\nsize = [1600, 1600, 40]\n'
        "pose = [200, 0, -20, 0, 0, 0]\n"
        + "".join(
            f'[[object]]\nname = "box{k}"\nshape = "box"\nsize = [200, 200, 200]\n'
            f"pose = [{x}, {y}, {z}, 0, 0, 0]\n"
            for k, (x, y, z) in enumerate(boxes)
        )
    )
    in_cell = tmp / "bench100_cell.pnd"
    in_cell.write_text(bench.read_text().replace("ROBOT ur5\n", "ROBOT ur5\nCELL cell10.toml\n", 1))
    cell_plan = plan_program(load_program(in_cell), robot)
    assert cell_plan.ok and cell_plan.cell is not None and len(cell_plan.cell.objects) == 10, [
        f for f in cell_plan.findings if f.severity == "error"
    ]
    c = cell_plan.clearance
    print(
        f"in the cell: smallest clearance {c.distance * 1e3:.1f} mm, {c.pair[0]} - {c.pair[1]} "
        f"at line {c.line} ({len(CollisionModel.for_cell(robot, cell_plan.cell).pairs)} pairs)\n"
    )
    # as `pendant check` does it (a new process: the collision model built), and as the web
    # pendant does on every edit (the model of the same robot in the same cell kept),
    # alternated with the program alone so that both see the same load on the machine
    alone, fresh, kept = [], [], []
    for _ in range(args.repeat):
        alone.append(in_process(bench, robot, 1))
        fresh.append(in_process(in_cell, robot, 1, fresh=True))
        kept.append(in_process(in_cell, robot, 1))
    alone, fresh, kept = map(statistics.median, (alone, fresh, kept))
    paired = []
    for _ in range(args.repeat):
        paired.append(
            median_wall([py, "-m", "pendant", "check", str(bench)], 1)
            - median_wall([py, "-m", "pendant", "check", str(empty)], 1)
        )
    paired = statistics.median(paired)

    many = []
    for seed in range(args.programs):
        p = tmp / f"many_{seed:02d}.pnd"
        p.write_text(make_program(100 + seed))
        many.append(p)
    t0 = time.perf_counter()
    check_programs(many, jobs=1)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    check_programs(many)
    parallel = time.perf_counter() - t0
    cli_all = median_wall([py, "-m", "pendant", "check", *map(str, many)], max(1, args.repeat // 3))

    row = "{:<66}{:>10}"
    print(row.format("what", "median"))
    print(row.format("python -c pass (the interpreter alone)", f"{bare * 1e3:.0f} ms"))
    hooks = site_import_hooks()
    if hooks:
        print(
            row.format(
                f"  of which site and its .pth imports ({', '.join(hooks)}; -S -c pass "
                "as the baseline; _sandboxing_* is a sandbox's, not on a user's machine)",
                f"{(bare - no_site) * 1e3:.0f} ms",
            )
        )
    print(row.format("start-up: pendant check on an empty UR5 program", f"{startup * 1e3:.0f} ms"))
    print(
        row.format(
            "check beyond start-up: read, parse, plan, report (in-process)",
            f"{beyond * 1e3:.0f} ms",
        )
    )
    print(
        row.format("  the same as a difference of command runs (noisier)", f"{paired * 1e3:.0f} ms")
    )
    print(
        row.format(
            "  again, beside the program in its cell of 10 objects:", f"{alone * 1e3:.0f} ms"
        )
    )
    print(
        row.format(
            f"  in a cell of 10 objects, model built ({fresh / alone:.2f}x, bar 2x)",
            f"{fresh * 1e3:.0f} ms",
        )
    )
    print(
        row.format(
            f"  in a cell of 10 objects, model kept ({kept / alone:.2f}x)", f"{kept * 1e3:.0f} ms"
        )
    )
    print(
        row.format(
            f"{args.programs} programs one after the other (in-process)", f"{serial * 1e3:.0f} ms"
        )
    )
    print(
        row.format(
            f"{args.programs} programs at once, a process per core ({os.cpu_count()} cores)",
            f"{parallel * 1e3:.0f} ms",
        )
    )
    print(
        row.format(
            f"  pendant check on all {args.programs} (start-up included)", f"{cli_all * 1e3:.0f} ms"
        )
    )
    print(f"  speed-up: {serial / parallel:.2f}x on {os.cpu_count()} cores\n")

    ok_startup, ok_check = startup < STARTUP_BAR, beyond <= CHECK_BAR
    ok_cell = fresh <= CELL_BAR * alone
    print(
        f"bar: start-up < {STARTUP_BAR * 1e3:.0f} ms: {startup * 1e3:.0f} ms "
        f"{'PASS' if ok_startup else 'FAIL'}"
    )
    print(
        f"bar: check <= {CHECK_BAR * 1e3:.0f} ms beyond start-up: {beyond * 1e3:.0f} ms "
        f"{'PASS' if ok_check else 'FAIL'}"
    )
    print(
        f"bar: in a 10-object cell <= {CELL_BAR:g}x the check without: {fresh / alone:.2f}x "
        f"{'PASS' if ok_cell else 'FAIL'}"
    )
    # the targets of issue #15 (printed, not part of the exit status)
    for what, value, target in (
        ("start-up", startup, STARTUP_TARGET),
        ("check beyond start-up", beyond, CHECK_TARGET),
    ):
        print(
            f"target (issue #15): {what} <= {target * 1e3:.0f} ms: {value * 1e3:.0f} ms "
            f"{'met' if value <= target else 'not met'}"
        )

    if args.profile:
        import cProfile
        import pstats

        prof = cProfile.Profile()
        prof.enable()
        check_program(bench)
        CollisionModel.cache_clear()
        check_program(in_cell)
        prof.disable()
        print()
        pstats.Stats(prof).sort_stats("cumulative").print_stats(18)
    return 0 if ok_startup and ok_check and ok_cell else 1


if __name__ == "__main__":
    raise SystemExit(main())
