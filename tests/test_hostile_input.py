"""Hostile or careless input to the commands ends in a clear error that says where and what:
never a traceback, never a hang (issue #10, "Tracebacks instead of clear errors").

* program files that are FIFOs, devices, directories or too large are 'unusable' findings;
* an output that cannot be written (``> /dev/full``) is one line on stderr and exit 2;
* one bad file among good ones: every file gets its report, in every format, in parallel,
  also when its check raises or its worker process is killed;
* a URDF whose mesh is ``/etc/passwd`` (or a FIFO): ``pendant serve`` exits 2 naming it;
* ``pendant serve --port 99999`` or an address it cannot bind: exit 2, no hang;
* temporaries left by a writer killed during a save are removed by the next save, those of
  live writers never.

Every command that could hang runs in a subprocess with a timeout.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from pendant import Robot, RobotLoadError
from pendant.check import check_programs
from pendant.check.commands import MAX_PROGRAM_FILE_BYTES
from pendant.storage import (
    FileTooLargeError,
    NotARegularFileError,
    read_file_bounded,
    save_text_atomic,
)

ROOT = Path(__file__).resolve().parent.parent
TIMEOUT = 120  # [s] for one command in a subprocess: far above its need, even on a busy machine
GOOD = (
    "ROBOT ur5\nPOINT a = J(-41.296, -84.818, 104.192, -109.374, -90, -131.296)\n"
    "PTP a v=80%\nWAIT 0.2s\n"
)
NO_FULL = not os.path.exists("/dev/full")


def pendant(*args, stdout=subprocess.PIPE, script: Path | None = None, env=None, timeout=TIMEOUT):
    """Run ``pendant ARGS`` (or ``python SCRIPT ARGS``) with this checkout's package."""
    environment = dict(os.environ, **(env or {}))
    environment["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    cmd = [sys.executable, str(script)] if script else [sys.executable, "-m", "pendant"]
    return subprocess.run(
        [*cmd, *map(str, args)],
        check=False,
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        timeout=timeout,
        env=environment,
    )


def assert_clear_error(result, *fragments: str, status: int = 2) -> str:
    """The command ended with `status`, a `pendant...: error:` line and no traceback."""
    err = result.stderr
    assert "Traceback" not in err, err
    assert result.returncode == status, (result.returncode, err)
    for fragment in fragments:
        assert fragment in err, err
    return err


@pytest.fixture
def good(tmp_path) -> tuple[Path, Path]:
    a, c = tmp_path / "a.pnd", tmp_path / "c.pnd"
    a.write_text(GOOD)
    c.write_text(GOOD)
    return a, c


# ---------------------------------------------------------------- 1. only regular files
def test_a_fifo_is_unusable_and_never_waited_for(tmp_path):
    fifo = tmp_path / "pipe.pnd"
    os.mkfifo(fifo)
    r = pendant("check", fifo)  # with no writer, open() alone would block forever
    assert r.returncode == 2, r.stderr
    assert f"{fifo}:1:1: error: unreadable: cannot read the program file: it is a FIFO" in r.stdout
    assert f"{fifo}: unusable (not a regular file)" in r.stdout


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_an_endless_device_is_unusable(device):
    if not os.path.exists(device):
        pytest.skip(f"{device} does not exist here")
    r = pendant("check", device, "--format", "json")
    assert r.returncode == 2, r.stderr
    (report,) = json.loads(r.stdout)["programs"]
    assert report["unusable"] == "not a regular file"
    assert "it is a character device, not a regular file" in report["findings"][0]["message"]


def test_run_refuses_a_fifo_too(tmp_path):
    fifo = tmp_path / "pipe.pnd"
    os.mkfifo(fifo)
    r = pendant("run", fifo, "--headless")
    assert_clear_error(
        r, f"{fifo}:1:1: error: unreadable: cannot read the program file: it is a FIFO"
    )


def test_a_directory_and_a_missing_file_are_unusable(tmp_path):
    folder = tmp_path / "folder.pnd"
    folder.mkdir()
    missing = tmp_path / "missing.pnd"
    folder_report, missing_report = check_programs([folder, missing], jobs=1)
    assert folder_report.unusable == "not a regular file"
    assert "it is a directory" in folder_report.findings[0].message
    assert missing_report.unusable == "unreadable"


def test_a_program_over_the_limit_is_unusable_and_one_at_the_limit_is_read(tmp_path):
    assert MAX_PROGRAM_FILE_BYTES >= 1_000_000  # programs of up to 1 MB of text are valid
    body = GOOD + "# padding\n" * ((MAX_PROGRAM_FILE_BYTES - len(GOOD)) // 10)
    at_limit = tmp_path / "at_limit.pnd"
    at_limit.write_text(body + "#" * (MAX_PROGRAM_FILE_BYTES - len(body)))
    assert at_limit.stat().st_size == MAX_PROGRAM_FILE_BYTES
    over = tmp_path / "over.pnd"
    over.write_text(body + "#" * (MAX_PROGRAM_FILE_BYTES - len(body) + 1))
    fine, large = check_programs([at_limit, over], jobs=1)
    assert fine.unusable is None and fine.ok, fine.findings
    assert large.unusable == "too large"
    message = large.findings[0].message
    assert f"{MAX_PROGRAM_FILE_BYTES + 1} bytes" in message
    assert f"{MAX_PROGRAM_FILE_BYTES} bytes" in message


def test_the_bounded_reader(tmp_path):
    p = tmp_path / "f"
    p.write_bytes(b"x" * 10)
    assert read_file_bounded(p, max_bytes=10) == b"x" * 10
    with pytest.raises(FileTooLargeError) as info:
        read_file_bounded(p, max_bytes=9)
    assert (info.value.size, info.value.limit, info.value.filename) == (10, 9, str(p))
    link = tmp_path / "link"
    link.symlink_to(p)
    assert read_file_bounded(link, max_bytes=10) == b"x" * 10  # a link to a file is followed
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(NotARegularFileError, match="FIFO") as info:
        read_file_bounded(tmp_path / "fifo", max_bytes=10)
    assert info.value.kind == "a FIFO (named pipe)"
    with pytest.raises(FileNotFoundError):
        read_file_bounded(tmp_path / "nothing", max_bytes=10)


# ---------------------------------------------------------------- 2. outputs that cannot be written
@pytest.mark.skipif(NO_FULL, reason="no /dev/full on this system")
@pytest.mark.parametrize("fmt", ["text", "json", "junit"])
def test_a_report_that_cannot_be_written_is_one_clear_line(good, fmt):
    with open("/dev/full", "w") as full:
        r = pendant("check", *good, "--format", fmt, stdout=full)
    err = assert_clear_error(r)
    assert err == "pendant: error: cannot write the report: No space left on device\n"


@pytest.mark.skipif(NO_FULL, reason="no /dev/full on this system")
@pytest.mark.parametrize("option, name", [("--csv", "out.csv"), ("--plot", "out.png")])
def test_run_outputs_that_cannot_be_written_are_clear_errors(good, tmp_path, option, name):
    out = tmp_path / name
    out.symlink_to("/dev/full")  # the output file is on a full device
    r = pendant("run", good[0], "--headless", option, out)
    assert_clear_error(r, "pendant run: error: cannot write", "No space left on device")


@pytest.mark.skipif(NO_FULL, reason="no /dev/full on this system")
def test_robots_to_a_full_device(tmp_path):
    with open("/dev/full", "w") as full:
        r = pendant("robots", stdout=full)
    assert_clear_error(r, "pendant: error: cannot write the output: No space left on device")


# ---------------------------------------------------------------- 3. one bad file among good ones
def bad_files(tmp_path: Path) -> list[Path]:
    fifo = tmp_path / "fifo.pnd"
    os.mkfifo(fifo)
    # (a folder, even one named folder.pnd, is searched for programs: tests/test_check_paths.py)
    big = tmp_path / "big.pnd"
    with open(big, "wb") as f:
        f.truncate(MAX_PROGRAM_FILE_BYTES + 1)
    latin1 = tmp_path / "latin1.pnd"
    latin1.write_bytes(b"ROBOT ur5\n# caf\xe9\n")
    bad = [fifo, big, latin1]
    if os.path.exists("/dev/zero"):
        bad.append(Path("/dev/zero"))
    return bad


def test_bad_files_among_good_ones_in_every_format_in_parallel(good, tmp_path):
    a, c = good
    bad = bad_files(tmp_path)
    paths = [a, *bad, c]
    text = pendant("check", *paths)  # two cores: several worker processes
    assert text.returncode == 2 and "Traceback" not in text.stderr, text.stderr
    summary = [line for line in text.stdout.splitlines() if ": error:" not in line]
    assert [line.split(": ")[0] for line in summary] == [str(p) for p in paths]
    assert summary[0].startswith(f"{a}: ok") and summary[-1].startswith(f"{c}: ok")
    assert all(": unusable (" in line for line in summary[1:-1])

    r = pendant("check", *paths, "--format", "json")
    programs = json.loads(r.stdout)["programs"]
    assert [p["path"] for p in programs] == [str(p) for p in paths]
    assert programs[0]["ok"] and programs[-1]["ok"] and programs[0]["cycle_time_s"] > 0
    assert all(p["unusable"] and p["findings"] for p in programs[1:-1])

    r = pendant("check", *paths, "--format", "junit")
    suites = ET.fromstring(r.stdout).findall("testsuite")
    assert [s.get("name") for s in suites] == [str(p) for p in paths]
    assert [s.get("failures") for s in suites] == ["0", *["1"] * len(bad), "0"]


PATCHED = r'''
"""pendant with a check that goes wrong for bad.pnd: in the worker processes too (they
fork from this process, or import this file as __mp_main__)."""
import os, signal, sys

import pendant.check.commands as commands

_real = commands.check_program


def check_program(path, *args, **kwargs):
    if os.path.basename(str(path)) == "bad.pnd":
        if os.environ["HOW"] == "raise":
            raise RuntimeError("a bug in the checker")
        os.kill(os.getpid(), signal.SIGKILL)  # the worker dies (segfault, OOM killer)
    return _real(path, *args, **kwargs)


commands.check_program = check_program

if __name__ == "__main__":
    from pendant import cli

    sys.exit(cli.main(sys.argv[1:]))
'''


@pytest.mark.parametrize("how", ["raise", "kill"])
@pytest.mark.parametrize("fmt", ["text", "json", "junit"])
def test_a_check_that_goes_wrong_only_spoils_its_own_report(good, tmp_path, how, fmt):
    a, c = good
    bad = tmp_path / "bad.pnd"
    bad.write_text(GOOD)
    b2 = tmp_path / "b2.pnd"
    b2.write_text(GOOD)
    script = tmp_path / "patched.py"
    script.write_text(PATCHED)
    paths = [a, bad, b2, c]
    r = pendant("check", *paths, "--format", fmt, script=script, env={"HOW": how})
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    expected = (
        "internal error while checking this program (please report it): "
        "RuntimeError: a bug in the checker"
        if how == "raise"
        else "the process checking this program ended abruptly"
    )
    unusable = "internal error" if how == "raise" else "checker crashed"
    if fmt == "text":
        lines = r.stdout.splitlines()
        assert f"{bad}:1:1: error: internal-error: {expected}" in r.stdout
        summary = [line for line in lines if ": error:" not in line]
        assert [line.split(": ")[0] for line in summary] == [str(p) for p in paths]
        assert summary[1] == f"{bad}: unusable ({unusable}): 1 error(s), 0 warning(s)"
        assert all(summary[i].startswith(f"{paths[i]}: ok") for i in (0, 2, 3))
    elif fmt == "json":
        programs = json.loads(r.stdout)["programs"]
        assert [p["path"] for p in programs] == [str(p) for p in paths]
        assert programs[1]["unusable"] == unusable
        assert programs[1]["findings"][0]["message"].startswith(expected)
        assert all(programs[i]["ok"] for i in (0, 2, 3))
    else:
        suites = ET.fromstring(r.stdout).findall("testsuite")
        assert [s.get("failures") for s in suites] == ["0", "1", "0", "0"]
        assert suites[1].find("testcase/failure").get("message").startswith(expected)


def test_check_programs_never_raises_for_one_program(good, tmp_path, monkeypatch):
    import pendant.check.commands as commands

    a, c = good
    real = commands.check_program

    def flaky(path, *args, **kwargs):
        if Path(path).name == "a.pnd":
            raise MemoryError("out of memory in the planner")
        return real(path, *args, **kwargs)

    monkeypatch.setattr(commands, "check_program", flaky)
    first, second = check_programs([a, c], jobs=1)
    assert first.unusable == "internal error" and "MemoryError" in first.findings[0].message
    assert first.findings[0].code == "internal-error"
    assert second.ok


def test_junit_is_well_formed_whatever_the_file_names(tmp_path):
    from pendant.check import format_junit
    from pendant.check.reports import ProgramReport
    from pendant.findings import Finding

    report = ProgramReport(
        "odd\x01\udcff\ufffe.pnd",
        "ur5",
        (Finding("syntax", "error", "bad \x0c here", line=1, col=1),),
        unusable="syntax error",
    )
    root = ET.fromstring(format_junit([report]))  # parses: every character is XML
    assert root.find("testsuite").get("name") == "odd\\x01\\udcff\\ufffe.pnd"


# ---------------------------------------------------------------- 4. meshes that are not meshes
def robot_with_meshes(tmp_path: Path, visual: dict[str, str], collision: str | None = None) -> Path:
    """A copy of the IRB 120 whose visual meshes named in `visual` are replaced (URDF text
    -> new text), optionally with a collision mesh `collision` on link_2."""
    folder = tmp_path / "robot"
    shutil.copytree(ROOT / "robots" / "irb120", folder)
    urdf = folder / "irb120.urdf"
    text = urdf.read_text()
    for old, new in visual.items():
        assert old in text
        text = text.replace(old, new)
    if collision:
        text = text.replace(
            '<link name="link_2">',
            f'<link name="link_2"><collision><geometry><mesh filename="{collision}"/>'
            "</geometry></collision>",
            1,
        )
    urdf.write_text(text)
    return urdf


def escape_to(folder: Path, target: str) -> str:
    """A relative path from `folder` that climbs to the root and down to `target`."""
    return "../" * len(folder.parts) + target.lstrip("/")


def test_check_meshes_names_a_mesh_that_is_not_a_mesh_file(tmp_path):
    climb = escape_to(tmp_path / "robot", "/etc/passwd")
    urdf = robot_with_meshes(
        tmp_path,
        {"meshes/link_2_body.stl": climb, "meshes/link_3_body.stl": "/etc/hostname"},
    )
    if not Path("/etc/passwd").is_file() or not Path("/etc/hostname").is_file():
        pytest.skip("needs /etc/passwd and /etc/hostname")
    robot = Robot.load(urdf)  # the kinematics do not need the meshes
    with pytest.raises(RobotLoadError) as info:
        robot.check_meshes()
    msg = str(info.value)
    assert str(urdf) in msg and "2 mesh file(s) cannot be drawn" in msg
    assert f"{climb} resolves to /etc/passwd, which is not a mesh file pendant reads" in msg
    assert "/etc/hostname resolves to /etc/hostname" in msg and "*.stl" in msg


def test_check_meshes_refuses_a_fifo(tmp_path):
    urdf = robot_with_meshes(tmp_path, {"meshes/link_2_body.stl": "meshes/pipe.stl"})
    os.mkfifo(urdf.parent / "meshes" / "pipe.stl")
    with pytest.raises(RobotLoadError, match=r"meshes/pipe.stl resolves to .*a FIFO"):
        Robot.load(urdf).check_meshes()


@pytest.mark.parametrize("mesh", ["climb", "../../../../etc/shadow", "/etc/passwd"])
def test_serve_exits_2_naming_the_mesh(tmp_path, mesh):
    if mesh == "climb":
        mesh = escape_to(tmp_path / "robot", "/etc/shadow")
    urdf = robot_with_meshes(tmp_path, {"meshes/link_2_body.stl": mesh})
    program = tmp_path / "p.pnd"
    program.write_text("PTP J(0, 0, 0, 0, 0, 0)\n")
    r = pendant("serve", program, "--robot", urdf, "--port", 0)
    err = assert_clear_error(r, "pendant: error: ", str(urdf), mesh)
    assert "ready at" not in r.stdout  # no server was started
    assert "cannot be drawn" in err or "not found" in err
    # pendant check does not draw the robot: the same robot is fine there
    r = pendant("check", ROOT / "programs" / "pick_place_irb120.pnd", "--robot", urdf)
    assert r.returncode in (0, 1) and "unknown-robot" not in r.stdout, r.stdout + r.stderr


def test_serve_refuses_a_collision_mesh_that_is_a_fifo(tmp_path):
    urdf = robot_with_meshes(tmp_path, {}, collision="meshes/pipe.stl")
    os.mkfifo(urdf.parent / "meshes" / "pipe.stl")
    program = tmp_path / "p.pnd"
    program.write_text("PTP J(0, 0, 0, 0, 0, 0)\n")
    r = pendant("serve", program, "--robot", urdf, "--port", 0, env={"PENDANT_MESHES": "collision"})
    assert_clear_error(r, "pendant: error: ", "mesh meshes/pipe.stl resolves to", "a FIFO")


# ---------------------------------------------------------------- 5. ports
@pytest.mark.parametrize("port", ["99999", "-1", "65536", "http"])
def test_serve_refuses_a_port_out_of_range(port):
    r = pendant("serve", "--port", port, timeout=60)
    assert_clear_error(r, "argument --port", "is not a port number (0 to 65535)")


def test_serve_refuses_an_address_it_cannot_bind(tmp_path):
    program = tmp_path / "p.pnd"
    program.write_text("PTP J(0, 0, 0, 0, 0, 0)\n")
    # 192.0.2.1 is TEST-NET-1 (RFC 5737): never an address of this machine
    r = pendant("serve", program, "--host", "192.0.2.1", "--port", 8080)
    assert_clear_error(r, "pendant: error: --host: 192.0.2.1 is not an address of this machine")


def test_free_port_moves_past_busy_ports_and_says_when_none_is_left():
    from pendant import InvalidInputError
    from pendant.web.address import free_port

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert free_port("127.0.0.1", port) > port
    assert free_port("127.0.0.1", 0) == 0
    for bad in (-1, 65536, 1.5, True):
        with pytest.raises(InvalidInputError, match="not a port number"):
            free_port("127.0.0.1", bad)
    with socket.socket() as last:
        last.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            last.bind(("127.0.0.1", 65535))
            last.listen()
        except OSError:
            pass  # taken by someone else: busy all the same
        with pytest.raises(InvalidInputError, match="every port from 65535 to 65535"):
            free_port("127.0.0.1", 65535)
    with pytest.raises(InvalidInputError, match="--host: cannot resolve"):
        free_port("no-such-host.invalid", 0)


# ---------------------------------------------------------------- 6. stale temporaries
HOLDER = r"""
import sys, time
from pendant import storage
fd, tmp = storage._create_temporary(__import__("pathlib").Path(sys.argv[1]), sys.argv[2])
print(tmp, flush=True)
time.sleep(60)  # a live writer: holds its temporary (and its lock) until killed
"""


def test_the_next_save_removes_stale_temporaries_only(tmp_path):
    path = tmp_path / "cell.pnd"
    path.write_text("PTP J(0, 0, 0, 0, 0, 0)\n")
    stale = [tmp_path / ".cell.pnd.0123abcd.tmp", tmp_path / ".cell.pnd.bak.89abcdef.tmp"]
    others = [
        tmp_path / ".other.pnd.0123abcd.tmp",  # another program's
        tmp_path / ".cell.pnd.notmine.tmp",  # not a name pendant makes
        tmp_path / "cell.pnd.0123abcd.tmp",
    ]
    for p in stale + others:
        p.write_text("half a save")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(tmp_path), "cell.pnd"],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        live = Path(holder.stdout.readline().strip())
        assert live.exists()
        save_text_atomic(path, "PTP J(1, 0, 0, 0, 0, 0)\n")
        assert path.read_text() == "PTP J(1, 0, 0, 0, 0, 0)\n"
        assert not any(p.exists() for p in stale)
        assert all(p.exists() for p in others)
        assert live.exists(), "a live writer's temporary must be left alone"
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait(timeout=30)
    save_text_atomic(path, "PTP J(2, 0, 0, 0, 0, 0)\n")
    assert not live.exists(), "once its writer is dead, its temporary is stale"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [path.name, path.name + ".bak", *(p.name for p in others)]
    )


SAVER = r"""
import sys
from pendant.storage import save_text_atomic
for k in range(int(sys.argv[2])):
    save_text_atomic(sys.argv[1], f"# writer {sys.argv[3]} save {k}\n" * (1 + k % 50))
"""


def test_writers_saving_at_once_never_remove_each_others_temporaries(tmp_path):
    path = tmp_path / "cell.pnd"
    path.write_text("# start\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    writers = [
        subprocess.Popen(
            [sys.executable, "-c", SAVER, str(path), "150", str(w)],
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for w in range(3)
    ]
    t0 = time.monotonic()
    for w in writers:
        _, err = w.communicate(timeout=TIMEOUT)
        assert w.returncode == 0, err  # a removed temporary would fail its rename
    assert time.monotonic() - t0 < TIMEOUT
    assert path.read_text().startswith("# writer ")
    assert not [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_the_help_states_the_size_limit(capsys):
    from pendant import cli

    with pytest.raises(SystemExit):
        cli.main(["check", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"over {MAX_PROGRAM_FILE_BYTES // 2**20} MiB" in text
