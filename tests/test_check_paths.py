"""What `pendant check` checks: folders searched recursively (sorted, stable), files and
folders mixed, an 'unreadable' file (not a syntax error), an empty folder (exit 5),
`--jobs`, `--shard K/N` (a partition, stable when programs are added), and the progress
line on a terminal only."""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
from pathlib import Path

import pytest

from pendant import cli
from pendant.check.selection import collect_programs, shard_of
from pendant.findings import CODES, EXIT_NO_PROGRAMS, EXIT_UNUSABLE

CLEAN = "ROBOT rr_planar\nPTP J(10, 20)\n"
BAD = "ROBOT rr_planar\nPTP J(10)\n"


def write(root: Path, rel: str, text: str = CLEAN) -> Path:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def run_check(capsys, *args):
    status = cli.main(["check", *map(str, args)])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def checked_paths(out: str) -> list[str]:
    return [r["path"] for r in json.loads(out)["programs"]]


def test_a_folder_is_checked_recursively_in_a_stable_order(tmp_path, capsys):
    for rel in ("b.pnd", "a.pnd", "sub/z.pnd", "sub/deeper/c.pnd", "A.pnd"):
        write(tmp_path / "programs", rel)
    write(tmp_path / "programs", "notes.txt", "not a program")
    write(tmp_path / "programs", ".git/hidden.pnd")
    folder = f"{tmp_path / 'programs'}/"
    status, out, _ = run_check(capsys, folder, "--format", "json")
    assert status == 0
    assert checked_paths(out) == [
        f"{folder}A.pnd",
        f"{folder}a.pnd",
        f"{folder}b.pnd",
        f"{folder}sub/deeper/c.pnd",
        f"{folder}sub/z.pnd",
    ]
    # the message is gone
    status, out, _ = run_check(capsys, folder)
    assert "Is a directory" not in out and "syntax" not in out


def test_files_and_folders_mixed_each_program_once(tmp_path, capsys):
    one = write(tmp_path, "one.pnd")
    write(tmp_path / "dir", "two.pnd", BAD)
    other = write(tmp_path, "other.txt")  # a file named explicitly: checked, whatever its name
    status, out, _ = run_check(capsys, one, tmp_path / "dir", other, one, "--format", "json")
    assert status == 1
    assert checked_paths(out) == [str(one), str(tmp_path / "dir" / "two.pnd"), str(other)]


def test_a_missing_file_is_unreadable_not_a_syntax_error(tmp_path, capsys):
    assert "unreadable" in CODES
    missing = tmp_path / "missing.pnd"
    status, out, _ = run_check(capsys, missing, write(tmp_path, "ok.pnd"))
    assert status == EXIT_UNUSABLE == 2
    assert f"{missing}:1:1: error: unreadable: cannot read the program file: " in out
    assert f"{missing}: unusable (unreadable)" in out


def test_an_empty_folder_is_its_own_exit_status(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    status, out, err = run_check(capsys, tmp_path / "empty")
    assert status == EXIT_NO_PROGRAMS == 5 and out == ""
    assert f"no programs (*.pnd) in {tmp_path / 'empty'}" in err
    # among other programs: a note, the others checked as usual
    status, out, err = run_check(capsys, tmp_path / "empty", write(tmp_path, "a.pnd"))
    assert status == 0 and "no programs (*.pnd) in" in err and ": ok: " in out


def make_tree(root: Path, count: int) -> list[str]:
    rels = [f"g{i % 3}/p{i:03d}.pnd" for i in range(count)]
    for rel in rels:
        write(root, rel)
    return rels


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_shards_partition_the_programs(tmp_path, capsys, n):
    make_tree(tmp_path / "progs", 23)
    everything = set(collect_programs([tmp_path / "progs"]).paths)
    seen: list[str] = []
    for k in range(1, n + 1):
        status, out, err = run_check(
            capsys, tmp_path / "progs", "--shard", f"{k}/{n}", "--jobs", "1", "--format", "json"
        )
        assert status == 0, err
        seen += checked_paths(out)
    assert len(seen) == len(set(seen))  # disjoint
    assert set(seen) == everything  # union: all


def test_a_programs_shard_does_not_move_when_others_are_added(tmp_path):
    rels = make_tree(tmp_path / "progs", 30)
    before = collect_programs([tmp_path / "progs"])
    make_tree(tmp_path / "more", 0)
    write(tmp_path / "progs", "g1/new.pnd")
    write(tmp_path / "progs", "aaa.pnd")
    after = collect_programs([tmp_path / "progs"])
    for n in (2, 3, 7):
        old = dict(zip(before.keys, (shard_of(k, n) for k in before.keys), strict=True))
        new = dict(zip(after.keys, (shard_of(k, n) for k in after.keys), strict=True))
        assert all(old[r] == new[r] for r in rels)
    # the key is the path relative to the folder given: the same wherever the folder is
    assert set(before.keys) == set(rels)
    assert shard_of("g0/p000.pnd", 4) == shard_of("g0/p000.pnd", 4) in (1, 2, 3, 4)


def test_an_empty_shard_is_not_an_error(tmp_path, capsys):
    write(tmp_path, "only.pnd")
    key = collect_programs([tmp_path]).keys[0]
    other = 1 if shard_of(key, 2) == 2 else 2
    status, out, err = run_check(capsys, tmp_path, "--shard", f"{other}/2", "--format", "json")
    assert status == 0 and checked_paths(out) == []
    assert f"shard {other}/2 has none of the 1 programs" in err


def test_shard_and_jobs_values_are_checked(tmp_path, capsys):
    write(tmp_path, "a.pnd")
    for bad in (["--shard", "0/3"], ["--shard", "4/3"], ["--shard", "x"], ["--jobs", "0"]):
        with pytest.raises(SystemExit) as exc:
            cli.main(["check", str(tmp_path), *bad])
        assert exc.value.code == 2
        assert "Traceback" not in capsys.readouterr().err


def test_jobs_give_the_same_reports(tmp_path, capsys):
    make_tree(tmp_path, 4)
    write(tmp_path, "g9/bad.pnd", BAD)
    results = [run_check(capsys, tmp_path, "--jobs", j, "--format", "json")[:2] for j in (1, 2)]
    assert results[0] == results[1] and results[0][0] == 1


def _pendant(args, **kwargs):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env.update(kwargs.pop("env", {}))
    return [sys.executable, "-m", "pendant", "check", *map(str, args)], env


def test_progress_on_a_terminal_only(tmp_path):
    make_tree(tmp_path, 3)
    cmd, env = _pendant([tmp_path, "--jobs", "1"])
    # a pipe: no progress line
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0 and "\r" not in proc.stderr and "[1/3]" not in proc.stderr

    def on_a_pty(extra_env):
        leader, follower = os.openpty()
        try:
            p = subprocess.Popen(
                cmd,
                env={**env, **extra_env},
                stdout=subprocess.PIPE,
                stderr=follower,
                stdin=subprocess.DEVNULL,
            )
            os.close(follower)
            follower = -1
            got = b""
            while True:
                ready, _, _ = select.select([leader], [], [], 300)
                if not ready:
                    break
                try:
                    chunk = os.read(leader, 4096)
                except OSError:  # EIO: the process closed its end
                    break
                if not chunk:
                    break
                got += chunk
            out, _ = p.communicate(timeout=300)
            return p.returncode, out.decode(), got.decode()
        finally:
            os.close(leader)
            if follower != -1:
                os.close(follower)

    status, out, err = on_a_pty({})
    assert status == 0 and out.count(": ok: ") == 3
    for i in (1, 2, 3):
        assert f"\r\x1b[K[{i}/3] {tmp_path}" in err
    assert err.endswith("\r\x1b[K")  # cleared at the end
    # CI=true: a CI log, even on a terminal
    status, _, err = on_a_pty({"CI": "true"})
    assert status == 0 and "[1/3]" not in err


def test_jobs_1_checks_in_this_process(tmp_path, capsys, monkeypatch):
    import concurrent.futures

    def no_processes(*args, **kwargs):
        raise AssertionError("--jobs 1 started worker processes")

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", no_processes)
    make_tree(tmp_path, 3)
    status, out, _ = run_check(capsys, tmp_path, "--jobs", "1")
    assert status == 0 and out.count(": ok: ") == 3
