"""The ``pendant`` command: ``serve`` (the web teach pendant), ``run`` and ``check``
(headless), plus ``robots`` to list the robots it knows."""

from __future__ import annotations

import argparse
import sys

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_FINDINGS, EXIT_UNUSABLE = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pendant",
        description="A teach pendant for industrial robots in the browser: jog, teach, replay "
        "PTP/LIN/CIRC programs, and validate them headless in CI.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    serve = sub.add_parser("serve", help="open the teach pendant in a browser")
    serve.add_argument("program", nargs="?", help="program file (.pnd) to load")
    serve.add_argument("--robot", help="robot name or URDF path (default: ur5)")
    serve.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=8080, help="port (default 8080)")

    exit_codes = ("exit status: 0 no error (warnings allowed), 1 an error finding, 2 unusable "
                  "input (missing or non-UTF-8 file, syntax error, unknown robot)")
    run = sub.add_parser("run", help="execute a program headless and write its trajectory",
                         description="Execute a program headless (on a simulated clock, from "
                         "the robot's home) and write its trajectory. Findings go to stderr as "
                         "FILE:LINE:COL: severity: code: message; execution stops before a "
                         "statement with an error. To replay it in the browser: pendant serve "
                         "PROGRAM.", epilog=exit_codes)
    run.add_argument("program", help="program file (.pnd)")
    run.add_argument("--headless", action="store_true",
                     help="run without a browser (the only mode of this command)")
    run.add_argument("--robot", metavar="SPEC",
                     help="robot name or URDF path (overrides the program's ROBOT)")
    run.add_argument("--csv", metavar="OUT", help="write the trajectory as CSV to OUT: t [s], "
                     "line, one column per joint (URDF name) [rad or m], tcp_x, tcp_y, tcp_z [m]")
    run.add_argument("--rate", type=float, metavar="HZ", help="sample rate of the CSV [Hz] "
                     "(default: the 250 Hz control rate)")
    run.add_argument("--plot", metavar="OUT.png", help="write a joint-velocity plot (PNG)")
    run.add_argument("--t1", action="store_true", help="manual reduced-speed mode T1: the TCP "
                     "is limited to 250 mm/s (faster motions are slowed, with a tcp-speed warning)")

    check = sub.add_parser("check", help="parse and plan programs, report findings",
                           description="Parse and plan each program completely, headless, and "
                           "report every finding. Several programs are checked in parallel, "
                           "one process per core.", epilog=exit_codes)
    check.add_argument("programs", nargs="+", metavar="PROGRAM", help="program files (.pnd)")
    check.add_argument("--robot", metavar="SPEC",
                       help="robot name or URDF path (overrides the program's ROBOT)")
    check.add_argument("--format", choices=["text", "json", "junit"], default="text",
                       help="text (FILE:LINE:COL: severity: code: message), json, or junit XML "
                       "(default: text)")
    check.add_argument("--t1", action="store_true", help="check as in manual reduced-speed "
                       "mode T1 (TCP at most 250 mm/s)")

    robots = sub.add_parser("robots", help="list the robots pendant can load")
    robots.add_argument("--verbose", "-v", action="store_true", help="also load each one")
    return parser


def _version() -> str:
    from . import __version__

    return __version__


def _cmd_robots(args) -> int:
    from .kinematics.catalog import available_robots, resolve_robot

    for name in available_robots():
        line = f"{name:18s} {resolve_robot(name).description}"
        if args.verbose:
            from .kinematics import Robot

            r = Robot.load(name)
            line += f"  [{r.dof} axes, TCP {r.tcp_frame}, IK {r.closed_form_family or 'numerical'}]"
        print(line)
    return EXIT_OK


def _cmd_check(args) -> int:
    from .checking import check_programs, exit_code, format_json, format_junit, format_text

    reports = check_programs(args.programs, args.robot, reduced_speed=args.t1)
    fmt = {"text": format_text, "json": format_json, "junit": format_junit}[args.format]
    sys.stdout.write(fmt(reports))
    return exit_code(reports)


def _cmd_run(args) -> int:
    from .checking import format_finding, open_program
    from .interpreter import Interpreter
    from .motion import MotionOptions

    if args.rate is not None and not (args.rate > 0 and args.rate < float("inf")):
        print(f"pendant run: error: --rate must be a positive number of Hz, got {args.rate}",
              file=sys.stderr)
        return EXIT_UNUSABLE
    program, robot, unusable = open_program(args.program, args.robot)
    if unusable is not None:
        for f in unusable.findings:
            print(format_finding(args.program, f), file=sys.stderr)
        return EXIT_UNUSABLE
    it = Interpreter(robot, program, options=MotionOptions(reduced_speed=args.t1))

    def show(event):
        if event.kind == "finding" and event.finding is not None:
            print(format_finding(args.program, event.finding), file=sys.stderr)
        elif event.kind == "error":
            where = f" before line {event.line}" if event.line is not None else ""
            print(f"pendant run: error: stopped{where}: the program has errors", file=sys.stderr)
        elif event.kind in ("done", "stopped"):
            print(f"pendant run: {event.kind}: {event.message}", file=sys.stderr)

    it.subscribe(show)
    plan = it.start()
    dt = 1.0 / args.rate if args.rate else it.options.dt
    rows = [(it.time, it.current_line or 0, it.q)]
    while it.state in ("running", "stepping"):
        q = it.advance(dt)
        rows.append((it.time, it.current_line or 0, q))
    try:
        if args.csv:
            _write_csv(args.csv, robot, rows)
            print(f"pendant run: wrote {len(rows)} samples to {args.csv}", file=sys.stderr)
        if args.plot:
            from .motion import Trajectory
            from .plots import plot_trajectory

            done = [s.trajectory for s in plan.segments if s.start_time <= it.time + 1e-9]
            if done:
                plot_trajectory(robot, Trajectory.concatenate(done), args.plot,
                                title=f"{program.name} on {robot.name}: joint velocities")
                print(f"pendant run: wrote {args.plot}", file=sys.stderr)
    except OSError as exc:
        print(f"pendant run: error: cannot write {exc.filename or 'the output'}: "
              f"{exc.strerror or exc}", file=sys.stderr)
        return EXIT_UNUSABLE
    return EXIT_OK if plan.ok and it.state == "done" else EXIT_FINDINGS


def _write_csv(path, robot, rows) -> None:
    """t [s], line, joints [rad or m], TCP position [m]: one row per sample."""
    import csv

    import numpy as np

    Q = np.array([r[2] for r in rows])
    P = robot.fk_positions(Q)
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["t", "line", *robot.joint_names, "tcp_x", "tcp_y", "tcp_z"])
        for (t, line, q), p in zip(rows, P, strict=True):
            w.writerow([f"{t:.6f}", line, *(f"{v:.9f}" for v in q), *(f"{v:.9f}" for v in p)])


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_OK
    from .errors import PendantError

    try:
        if args.command == "robots":
            return _cmd_robots(args)
        if args.command == "check":
            return _cmd_check(args)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "serve":
            from .web.app import serve_main

            return serve_main(args)
        parser.error(f"unknown command {args.command}")
    except PendantError as exc:
        print(f"pendant: error: {exc}", file=sys.stderr)
        return EXIT_UNUSABLE
    except KeyboardInterrupt:
        return 130
    return EXIT_OK
