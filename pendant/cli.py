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

    run = sub.add_parser("run", help="execute a program headless and write its trajectory")
    run.add_argument("program", help="program file (.pnd)")
    run.add_argument("--headless", action="store_true", help="run without a browser")
    run.add_argument("--robot", help="robot name or URDF path (overrides the program's ROBOT)")
    run.add_argument("--csv", help="write the trajectory as CSV to this file")
    run.add_argument("--rate", type=float, help="sample rate of the CSV [Hz]")
    run.add_argument("--plot", help="write a joint-velocity plot (PNG)")

    check = sub.add_parser("check", help="parse and plan programs, report findings")
    check.add_argument("programs", nargs="+", help="program files (.pnd)")
    check.add_argument("--robot", help="robot name or URDF path (overrides the program's ROBOT)")
    check.add_argument("--format", choices=["text", "json", "junit"], default="text")

    robots = sub.add_parser("robots", help="list the robots pendant can load")
    robots.add_argument("--verbose", "-v", action="store_true", help="also load each one")
    return parser


def _version() -> str:
    from . import __version__

    return __version__


def _cmd_robots(args) -> int:
    from .catalog import available_robots, resolve_robot

    for name in available_robots():
        line = f"{name:18s} {resolve_robot(name).description}"
        if args.verbose:
            from .robot import Robot

            r = Robot.load(name)
            line += f"  [{r.dof} axes, TCP {r.tcp_frame}, IK {r.closed_form_family or 'numerical'}]"
        print(line)
    return EXIT_OK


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
        print(f"pendant {args.command}: not available yet in this version", file=sys.stderr)
        return EXIT_UNUSABLE
    except PendantError as exc:
        print(f"pendant: error: {exc}", file=sys.stderr)
        return EXIT_UNUSABLE
