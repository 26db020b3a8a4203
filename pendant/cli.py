"""The ``pendant`` command: ``serve`` (the web teach pendant), ``run`` and ``check``
(headless), ``export`` (to a controller's language), ``import`` (back from one), plus
``robots`` to list the robots it knows."""

from __future__ import annotations

import argparse
import gc
import os
import sys

__all__ = ["main", "build_parser"]

# nothing of pendant at the top: --help and --version answer before any of it is imported


def _one_blas_thread() -> None:
    """OpenBLAS starts a thread per core when numpy is first imported (7 ms of a check's
    start-up on a quiet 2-core machine, tens of ms on a busy one), for matrix sizes pendant
    never has (its are 6 x 6; the checks run in parallel processes, --jobs): a command runs
    with one, unless OPENBLAS_NUM_THREADS says otherwise. Nothing changes once numpy is
    imported (main() called from a program that uses it)."""
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


class _Collector:
    """The garbage collector is off while numpy, pendant and the parser are imported (what
    they allocate lives on: its 40-odd collections found nothing to free in 6-14 ms of a
    check's start-up), and runs again once the command's modules are (:meth:`started`)."""

    def __init__(self):
        self.was_on = gc.isenabled()
        gc.disable()

    def started(self) -> None:
        if self.was_on:
            gc.enable()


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
    _add_tcp(serve)
    serve.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    serve.add_argument(
        "--port",
        type=_port,
        default=8080,
        help="TCP port from 0 to 65535 (default 8080; the next free one if busy; 0: any free)",
    )

    exit_codes = (
        "exit status: 0 no error (warnings allowed), 1 an error finding, 2 unusable "
        "input (a missing, non-regular, over 2 MiB or non-UTF-8 file, a syntax error, an "
        "unknown robot, a check that failed) or an output that cannot be written"
    )
    run = sub.add_parser(
        "run",
        help="execute a program headless and write its trajectory",
        description="Execute a program headless (on a simulated clock, from "
        "the robot's home) and write its trajectory. Findings go to stderr as "
        "FILE:LINE:COL: severity: code: message; execution stops before a "
        "statement with an error. To replay it in the browser: pendant serve "
        "PROGRAM.",
        epilog=exit_codes,
    )
    run.add_argument("program", help="program file (.pnd)")
    run.add_argument(
        "--headless",
        action="store_true",
        help="run without a browser (the only mode of this command)",
    )
    _add_robot(run)
    run.add_argument(
        "--csv",
        metavar="OUT",
        help="write the trajectory as CSV to OUT: t [s], "
        "line, one column per joint (URDF name) [rad or m], tcp_x, tcp_y, tcp_z [m]",
    )
    run.add_argument(
        "--rate",
        type=float,
        metavar="HZ",
        help="sample rate of the CSV [Hz] (default: the 250 Hz control rate)",
    )
    run.add_argument("--plot", metavar="OUT.png", help="write a joint-velocity plot (PNG)")
    run.add_argument(
        "--format",
        choices=["text", "json"],
        default="text",
        help="json: also write a report of the run to stdout at the end (how it ended, the "
        "findings, where each UNTIL CONTACT stopped); findings go to stderr either way",
    )
    run.add_argument(
        "--t1",
        action="store_true",
        help="manual reduced-speed mode T1: the TCP "
        "is limited to 250 mm/s (faster motions are slowed, with a tcp-speed warning)",
    )

    check = sub.add_parser(
        "check",
        help="parse and plan programs, report findings",
        description="Parse and plan each program completely, headless, and "
        "report every finding. A folder is searched recursively for *.pnd files "
        "(sorted; hidden folders skipped). Several programs are checked in "
        "parallel, one process per core (--jobs).",
        epilog=exit_codes + "; 5 no program to check (an empty folder; not an empty --shard)",
    )
    check.add_argument(
        "programs",
        nargs="+",
        metavar="PATH",
        help="program files (.pnd, any name) and folders (every *.pnd in them and below)",
    )
    check.add_argument(
        "--jobs",
        "-j",
        type=_jobs,
        metavar="N",
        help="check in N processes (default: one per core; 1: in this process)",
    )
    check.add_argument(
        "--shard",
        type=_shard,
        metavar="K/N",
        help="check only shard K of N (1 <= K <= N): a program's shard is a hash of its path "
        "relative to the folder given (or of the file's path as given), so adding a program "
        "never moves the others; an empty shard is not an error",
    )
    _add_robot(check)
    check.add_argument(
        "--format",
        choices=["text", "json", "junit"],
        default="text",
        help="text (FILE:LINE:COL: severity: code: message), json, or junit XML (default: text)",
    )
    check.add_argument(
        "--t1",
        action="store_true",
        help="check as in manual reduced-speed mode T1 (TCP at most 250 mm/s)",
    )

    export = sub.add_parser(
        "export",
        help="write a checked program in a robot controller's language",
        description="Check a program as pendant check does (its findings go to stderr), then "
        "write it as the controller's own program: --to urscript for the UR arms (a def ... "
        "end program: set_tcp, movej, movel, movec, sleep), --to krl for KUKA arms (a .src/.dat "
        "pair: PTP, LIN, CIRC, E6AXIS, E6POS with S and T), --to rapid for ABB arms (a MODULE: "
        "jointtarget, robtarget with confdata, MoveAbsJ, MoveJ, MoveL, MoveC); the README's "
        "Export section has the table of what maps to what. "
        "A program with an error is not exported unless --force.",
        epilog="exit status: 0 exported, 1 not exported (an error finding without --force, "
        "or a statement the format cannot express, such as a motion in contact), 2 unusable "
        "input or an output that cannot be written",
    )
    export.add_argument("program", help="program file (.pnd)")
    export.add_argument(
        "--to",
        required=True,
        choices=["urscript", "rapid", "krl"],
        help="the controller's language: urscript (UR arms), rapid (ABB, a .mod module), krl "
        "(KUKA, a .src/.dat pair: with -o OUT.src the .dat beside it; on stdout both, a comment "
        "line between)",
    )
    export.add_argument(
        "-o", "--output", metavar="OUT", help="write to OUT (atomically; default: stdout)"
    )
    export.add_argument(
        "--force",
        action="store_true",
        help="export a program with check errors too (its failing statements as comments)",
    )
    _add_robot(export)

    imp = sub.add_parser(
        "import",
        help="read a robot controller's program back into a .pnd program",
        description="Read what pendant export writes (and the same subset written by hand) "
        "into a .pnd program: URScript (.script: set_tcp, movej, movel, movec, sleep), KRL "
        "(.src with the .dat beside it: PTP, LIN, CIRC, E6AXIS, E6POS with S and T, $VEL, "
        "$ACC, $APO, WAIT SEC), RAPID (.mod: jointtarget, robtarget with confdata, MoveAbsJ, "
        "MoveJ, MoveL, MoveC, WaitTime); the README's Import section has the table of what "
        "maps back. The robot is the export header's (robot: NAME) or --robot's. Whatever it "
        "does not understand is an error FILE:LINE:COL.",
        epilog="exit status: 0 imported, 1 not (an error in the file, or OUT exists without "
        "--force), 2 an output that cannot be written",
    )
    imp.add_argument("file", help="the controller's program (.script, .src, .mod)")
    imp.add_argument(
        "-o", "--output", metavar="OUT", help="write to OUT.pnd (atomically; default: stdout)"
    )
    imp.add_argument("--force", action="store_true", help="write over an existing OUT")
    imp.add_argument(
        "--robot",
        metavar="NAME",
        help="the robot, for a file without the export's header comment (robot: NAME); with "
        "one, it must name the same robot",
    )

    robots = sub.add_parser("robots", help="list the robots pendant can load")
    robots.add_argument("--verbose", "-v", action="store_true", help="also load each one")
    return parser


def _add_robot(command: argparse.ArgumentParser) -> None:
    """--robot and --tcp of a command that reads a program (check, run, export)."""
    command.add_argument(
        "--robot", metavar="SPEC", help="robot name or URDF path (overrides the program's ROBOT)"
    )
    _add_tcp(command)


def _add_tcp(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--tcp",
        metavar="FRAME",
        help="TCP frame; on a tree-shaped robot (two arms, an arm on a base) it also chooses "
        "the arm: the chain from the root to FRAME (default: the robot's own, tool0, else the "
        "longest arm's tip)",
    )


def _port(text: str) -> int:
    """A ``--port`` value: a whole number from 0 to 65535."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number (0 to 65535)") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{port} is not a port number (0 to 65535)")
    return port


def _jobs(text: str) -> int:
    """A ``--jobs`` value: a whole number of processes, at least 1."""
    try:
        jobs = int(text)
    except ValueError:
        jobs = 0
    if jobs < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of processes (1 or more)")
    return jobs


def _shard(text: str) -> tuple[int, int]:
    """A ``--shard`` value: K/N."""
    from .check.selection import parse_shard

    try:
        return parse_shard(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _version() -> str:
    from . import __version__

    return __version__


def _cmd_robots(args) -> int:
    from .findings import EXIT_OK
    from .kinematics.catalog import available_robots, resolve_robot

    for name in available_robots():
        line = f"{name:18s} {resolve_robot(name).description}"
        if args.verbose:
            from .kinematics import Robot

            r = Robot.load(name)
            line += f"  [{r.dof} axes, TCP {r.tcp_frame}, IK {r.closed_form_family or 'numerical'}]"
        print(line)
    return EXIT_OK


def _cmd_check(args, collector: _Collector) -> int:
    from .check import FORMATS, check_programs, exit_code
    from .check.progress import TerminalProgress
    from .check.selection import collect_programs, shard_of
    from .findings import EXIT_NO_PROGRAMS, EXIT_UNUSABLE

    collector.started()
    selected = collect_programs(args.programs)
    for folder in selected.empty_folders:
        _note(f"no programs (*.pnd) in {folder}")
    if not selected.paths:
        _error("no programs to check")
        return EXIT_NO_PROGRAMS
    paths = selected.paths
    if args.shard is not None:
        k, n = args.shard
        paths = [p for p, key in zip(paths, selected.keys, strict=True) if shard_of(key, n) == k]
        if not paths:
            _note(f"shard {k}/{n} has none of the {len(selected.paths)} programs: nothing to check")
    progress = TerminalProgress(sys.stderr)
    try:
        reports = check_programs(
            paths,
            args.robot,
            jobs=args.jobs,
            reduced_speed=args.t1,
            tcp_frame=args.tcp,
            progress=progress,
        )
    finally:
        progress.clear()
    try:
        _write_stdout(FORMATS[args.format](reports))
    except BrokenPipeError:
        raise
    except OSError as exc:  # > /dev/full, a disk full, an I/O error
        _drop_stdout()
        _error(f"cannot write the report: {exc.strerror or exc}")
        return EXIT_UNUSABLE
    return exit_code(reports)


def _write_stdout(text: str) -> None:
    """Write `text` to stdout and flush it, so that a write error is raised here. Written
    as UTF-8 bytes, with the undecodable bytes of file names given back as they were
    (surrogateescape), whatever the locale."""
    out = sys.stdout
    buffer = getattr(out, "buffer", None)
    if buffer is None:  # a text stream (a test's capture): it takes text as it is
        out.write(text)
        out.flush()
        return
    out.flush()
    buffer.write(text.encode("utf-8", errors="surrogateescape"))
    buffer.flush()


def _error(message: str) -> None:
    """``pendant: error: MESSAGE`` on stderr, best effort (stderr may be unwritable too)."""
    try:
        print(f"pendant: error: {message}", file=sys.stderr, flush=True)
    except OSError:
        pass


def _note(message: str) -> None:
    """``pendant check: MESSAGE`` on stderr, best effort."""
    try:
        print(f"pendant check: {message}", file=sys.stderr, flush=True)
    except OSError:
        pass


def _drop_stdout() -> None:
    """Point stdout at /dev/null once it cannot be written (a full disk, a closed pipe): what
    its buffer still holds is lost anyway, and exiting must not fail on it again."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, sys.stdout.fileno())
        finally:
            os.close(null)
    except (OSError, ValueError, AttributeError):
        pass  # not a real file (a test's capture): nothing to drop


def _cmd_run(args, collector: _Collector) -> int:
    from .check import run_program

    collector.started()
    return run_program(
        args.program,
        args.robot,
        csv_path=args.csv,
        rate=args.rate,
        plot_path=args.plot,
        reduced_speed=args.t1,
        tcp_frame=args.tcp,
        report_format=args.format,
    )


def main(argv: list[str] | None = None) -> int:
    _one_blas_thread()
    collector = _Collector()
    try:
        return _main(argv, collector)
    finally:
        collector.started()


def _main(argv: list[str] | None, collector: _Collector) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from .errors import PendantError
    from .findings import EXIT_OK, EXIT_UNUSABLE

    if args.command is None:
        parser.print_help()
        return EXIT_OK
    if args.command not in ("check", "run"):
        collector.started()

    try:
        if args.command == "robots":
            return _cmd_robots(args)
        if args.command == "check":
            return _cmd_check(args, collector)
        if args.command == "run":
            return _cmd_run(args, collector)
        if args.command == "export":
            from .export import export_command

            return export_command(
                args.program,
                args.to,
                output=args.output,
                force=args.force,
                robot_spec=args.robot,
                tcp_frame=args.tcp,
            )
        if args.command == "import":
            from .importing.command import import_command

            return import_command(
                args.file, output=args.output, force=args.force, robot_spec=args.robot
            )
        if args.command == "serve":
            from .web.app import serve_main

            return serve_main(args)
        parser.error(f"unknown command {args.command}")
    except PendantError as exc:
        _error(str(exc))
        return EXIT_UNUSABLE
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # the reader went away (``pendant robots | head``): stop quietly, as Unix tools do
        _drop_stdout()
        return 141
    except OSError as exc:
        # what the system refused (an output that cannot be written, stderr full, ...): one
        # line, not a traceback
        import errno

        if exc.filename:
            where = f"{exc.filename}: "
        elif exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO):
            where = "cannot write the output: "
        else:
            where = ""
        try:
            sys.stdout.flush()
        except OSError:
            _drop_stdout()  # stdout was the one that failed
        _error(f"{where}{exc.strerror or exc}")
        return EXIT_UNUSABLE
    return EXIT_OK
