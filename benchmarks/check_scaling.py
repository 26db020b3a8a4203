"""How ``pendant check`` scales (issue #15): with the program's length, with its cycle time,
and with the number of programs and of cores.

    python benchmarks/check_scaling.py [--sizes 10,100,1000,10000] [--programs 1000]
                                       [--jobs 1,2] [--skip-curve] [--skip-many]

1. The curve: generated clean UR5 programs (the mix of ``benchmarks/check_speed.py``: PTP,
   LIN, CIRC, WAIT) of each size, checked in-process after start-up (read, parse, plan with
   every check, report; the robot loaded once): instructions, total ms, ms per instruction
   (and CPU ms per instruction, which a busy machine changes less), and the Python heap's
   peak (tracemalloc) and the peak resident memory of a fresh ``pendant check`` process on
   it. Bar: the time per instruction flat from 10 to 10 000 (the largest within 1.5x of the
   100-instruction one); memory in proportion to the text. The programs move among ten
   points, so a longer one repeats more of its motions, which a plan plans once (its memo of
   motions): the curve is printed as ``pendant check`` runs, and again with the memo off
   (every motion planned), the work per instruction, which the bar is taken on.
2. Memory against cycle time: the 300-instruction program, and the same with every speed
   divided by ten (the same text, about ten times the cycle time): the heap's peak and the
   process's peak resident memory. Bar: the slow one within 1.25x of the fast one.
3. Many programs: --programs files (20-instruction programs, 25 different ones repeated) in a
   folder, ``pendant check FOLDER --jobs N`` for each N of --jobs, as a CI job runs it
   (start-up included): wall time, programs per second, the speed-up over --jobs 1, and that
   the JSON reports of every run are the same, and the CPU seconds the run took (user and
   system, all its processes: the work the parallel run adds; on a busy machine the wall
   time's speed-up is bounded by the cores the others leave). Bar: near 2x on 2 cores
   (>= 1.7x).

The machine is shared: numbers are medians, and the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from check_speed import make_program  # noqa: E402

from pendant.check import ProgramReport, format_text, open_program  # noqa: E402
from pendant.execution import PlanningLimits, plan_program  # noqa: E402
from pendant.execution import planner as planner_module  # noqa: E402
from pendant.motion import MotionOptions  # noqa: E402

# a 10 000-instruction program of this mix has about 600 000 LIN and CIRC samples, twice what
# pendant check plans in one program (PlanningLimits.ik_samples): the limits are lifted here,
# the work per sample is the same
UNLIMITED = PlanningLimits(cycle_time=1e9, ik_samples=10**9, ptp_samples=10**10)

FLAT_BAR = 1.5  # the largest program's ms per instruction over the 100-instruction one's
MEMORY_BAR = 1.25  # peak memory of the slow program over the fast one
PARALLEL_BAR = 1.7  # 2 cores over 1

RSS_PROBE = (
    "import sys\n"
    "sys.path.insert(0, sys.argv[2])\n"
    "from check_scaling import check_program\n"
    "report = check_program(sys.argv[1])\n"
    "status = open('/proc/self/status').read()\n"
    "print(report.ok, status.split('VmHWM:')[1].split()[0])\n"
)


def check_program(path) -> ProgramReport:
    """What :func:`pendant.check.check_program` does (read, parse, load the robot, plan
    statement by statement with every check and the samples dropped, report), with the
    planning limits lifted."""
    program, robot, unusable = open_program(path)
    assert unusable is None, unusable
    plan = plan_program(
        program, robot, options=MotionOptions(), keep_samples=False, limits=UNLIMITED
    )
    report = ProgramReport(str(path), "ur5", plan.findings, cycle_time_s=plan.cycle_time)
    format_text([report])
    return report


def slowed(text: str, factor: int = 10) -> str:
    """The same program with every speed divided by `factor` (the same length of text)."""

    def lin(m):
        return f"v={float(m.group(1)) / factor:g}mm/s"

    def ptp(m):
        return f"v={float(m.group(1)) / factor:g}%"

    return re.sub(r"v=([\d.]+)%", ptp, re.sub(r"v=([\d.]+)mm/s", lin, text))


def timed_check(path: Path, repeat: int) -> tuple[float, object, float]:
    """Median seconds of an in-process check of `path`, the last report, and the median
    CPU seconds of this process per check (what the load of a shared machine barely
    changes)."""
    times, cpu, report = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        report = check_program(path)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(times), report, statistics.median(cpu)


def heap_peak(path: Path) -> int:
    """Peak bytes the Python heap grew by while checking `path` (tracemalloc)."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    check_program(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak - base


def rss_peak(path: Path) -> int:
    """Peak resident memory [KiB] of a fresh process checking `path` (VmHWM: getrusage's
    ru_maxrss would count the parent's memory at the fork)."""
    r = subprocess.run(
        [sys.executable, "-c", RSS_PROBE, str(path), str(ROOT / "benchmarks")],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return int(r.stdout.split()[-1])


def curve(tmp: Path, sizes: list[int]) -> bool:
    print("1. the time per instruction, in-process after start-up (medians), as pendant runs")
    curve_of(tmp, sizes)
    print("   ... and with the plan's memo of motions off (every motion planned again)")
    entries = planner_module._MEMO_ENTRIES
    planner_module._MEMO_ENTRIES = 1  # one entry: the memo remembers nothing a program repeats
    try:
        per = curve_of(tmp, sizes)
    finally:
        planner_module._MEMO_ENTRIES = entries
    base = per.get(100, per[min(per)])
    worst = max(per.values()) / base
    ok = worst <= FLAT_BAR
    print(
        f"bar: ms per instruction (memo off) within {FLAT_BAR}x of the 100-instruction "
        f"program's at every size: worst {worst:.2f}x {'PASS' if ok else 'FAIL'}\n"
    )
    return ok


def curve_of(tmp: Path, sizes: list[int]) -> dict[int, float]:
    """Print the curve's rows; the seconds per instruction by size."""
    row = "{:>13} {:>10} {:>10} {:>9} {:>9} {:>12} {:>12} {:>9}"
    print(
        row.format(
            "instructions",
            "bytes",
            "total ms",
            "ms/instr",
            "CPU ms/i",
            "heap peak",
            "RSS peak",
            "cycle",
        )
    )
    per = {}
    heaps = {}
    for n in sizes:
        path = tmp / f"curve_{n}.pnd"
        path.write_text(make_program(4, n))
        check_program(path)  # warm: caches, first-call costs
        # a short program takes a few ms: more runs, or one slow run (a collection, the
        # machine's other work) moves its median
        repeat = 21 if n <= 10 else 7 if n <= 100 else 3 if n <= 1000 else 1
        seconds, report, cpu = timed_check(path, repeat)
        assert report.ok, [f for f in report.findings if f.severity == "error"][:3]
        per[n] = seconds / n
        heaps[n] = heap_peak(path)
        print(
            row.format(
                n,
                path.stat().st_size,
                f"{seconds * 1e3:.1f}",
                f"{per[n] * 1e3:.3f}",
                f"{cpu / n * 1e3:.3f}",
                f"{heaps[n] / 2**20:.2f} MiB",
                f"{rss_peak(path) / 1024:.0f} MiB",
                f"{report.cycle_time_s:.0f} s",
            )
        )
    return per


def memory_vs_cycle_time(tmp: Path, n: int = 300) -> bool:
    print(f"2. memory against cycle time ({n} instructions)")
    fast = tmp / f"fast_{n}.pnd"
    slow = tmp / f"slow_{n}.pnd"
    fast.write_text(make_program(4, n))
    slow.write_text(slowed(fast.read_text()))
    row = "{:<34} {:>10} {:>12} {:>12} {:>10}"
    print(row.format("program", "cycle", "heap peak", "RSS peak", "check ms"))
    peaks = {}
    for name, path in (("as generated", fast), ("every speed / 10", slow)):
        seconds, report, _ = timed_check(path, 1)
        assert report.ok, [f for f in report.findings if f.severity == "error"][:3]
        peaks[name] = (heap_peak(path), rss_peak(path))
        print(
            row.format(
                name,
                f"{report.cycle_time_s:.0f} s",
                f"{peaks[name][0] / 2**20:.2f} MiB",
                f"{peaks[name][1] / 1024:.0f} MiB",
                f"{seconds * 1e3:.0f}",
            )
        )
    (hf, rf), (hs, rs) = peaks.values()
    ok = hs <= MEMORY_BAR * hf and rs <= MEMORY_BAR * rf
    print(
        f"bar: the slow program's peaks within {MEMORY_BAR}x of the fast one's: heap "
        f"{hs / hf:.2f}x, RSS {rs / rf:.2f}x {'PASS' if ok else 'FAIL'}\n"
    )
    return ok


def many(tmp: Path, count: int, jobs: list[int], repeat: int) -> bool:
    folder = tmp / "many"
    folder.mkdir()
    distinct = [make_program(1000 + k, 20) for k in range(25)]
    for i in range(count):
        (folder / f"p{i:05d}.pnd").write_text(distinct[i % len(distinct)])
    print(
        f"3. {count} programs of 20 instructions: pendant check FOLDER --jobs N --format json "
        f"(start-up included; {os.cpu_count()} cores, load average "
        f"{os.getloadavg()[0]:.2f} before)"
    )
    row = "{:>6} {:>10} {:>14} {:>9} {:>12}"
    print(row.format("jobs", "wall s", "programs/s", "speed-up", "CPU s"))
    walls, cpus, outputs = {}, {}, {}
    for _ in range(repeat):  # alternated, so that each N sees the same load
        for j in jobs:
            t0, c0 = time.perf_counter(), _children_cpu()
            r = subprocess.run(
                [sys.executable, "-m", "pendant", "check", str(folder), "--jobs", str(j)]
                + ["--format", "json"],
                capture_output=True,
                check=False,
                cwd=ROOT,
            )
            walls.setdefault(j, []).append(time.perf_counter() - t0)
            cpus.setdefault(j, []).append(_children_cpu() - c0)
            assert r.returncode == 0, r.stderr[-2000:]
            outputs[j] = json.loads(r.stdout)
        print(f"  (the machine's own 2-process speed-up now: {machine_speedup():.2f}x)")
    first = outputs[jobs[0]]
    assert all(out == first for out in outputs.values()), "the reports differ between --jobs"
    one = statistics.median(walls[jobs[0]])
    best = 1.0
    for j in jobs:
        wall = statistics.median(walls[j])
        best = max(best, one / wall)
        cpu = statistics.median(cpus[j])
        print(
            row.format(j, f"{wall:.2f}", f"{count / wall:.0f}", f"{one / wall:.2f}x", f"{cpu:.1f}")
        )
    ok = best >= PARALLEL_BAR
    print(
        f"the JSON reports of every run are equal; load average {os.getloadavg()[0]:.2f} after\n"
        f"bar: >= {PARALLEL_BAR}x on 2 cores: {best:.2f}x {'PASS' if ok else 'FAIL'}\n"
    )
    return ok


def _spin(n: int) -> int:
    total = 0
    for i in range(n):
        total += i
    return total


def machine_speedup() -> float:
    """What two processes get over one right now on a pure-Python loop (the cores the
    machine's other users leave): the bound of any parallel speed-up measured beside it."""
    from concurrent.futures import ProcessPoolExecutor

    work = [2_000_000] * 8
    t0 = time.perf_counter()
    for n in work:
        _spin(n)
    one = time.perf_counter() - t0
    t0 = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_spin, work))
    return one / (time.perf_counter() - t0)


def _children_cpu() -> float:
    """User and system CPU seconds of the finished child processes so far (and theirs)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", default="10,100,1000,10000", help="instructions, comma-separated")
    ap.add_argument("--programs", type=int, default=1000, help="programs checked at once")
    ap.add_argument("--jobs", default="1,2", help="--jobs values to compare, comma-separated")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each --jobs (median)")
    ap.add_argument("--skip-curve", action="store_true", help="skip parts 1 and 2")
    ap.add_argument("--skip-many", action="store_true", help="skip part 3")
    args = ap.parse_args(argv)
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}\n")
    tmp = Path(tempfile.mkdtemp(prefix="pendant-scaling-"))
    ok = True
    if not args.skip_curve:
        ok &= curve(tmp, [int(s) for s in args.sizes.split(",")])
        ok &= memory_vs_cycle_time(tmp)
    if not args.skip_many:
        ok &= many(tmp, args.programs, [int(j) for j in args.jobs.split(",")], args.repeat)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
