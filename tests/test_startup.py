"""Start-up is lazy, as promised: ``import pendant``, ``pendant --version`` and
``pendant check --help`` import neither Pinocchio nor viser; ``pendant check`` of a
closed-form arm without a cell imports neither Pinocchio nor coal (nor numpy.random), with a
cell it imports Pinocchio, and never viser."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

PROBE = r"""
import contextlib, io, json, sys
argv = json.loads(sys.argv[1])
out = io.StringIO()
code = None
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
    if argv is None:
        import pendant  # noqa: F401
        code = 0
    else:
        from pendant.cli import main
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
heavy = [
    m
    for m in ("pinocchio", "coal", "numpy.random", "viser", "matplotlib", "trimesh", "yourdfpy")
    if m in sys.modules
]
print(json.dumps({"code": code, "heavy": heavy, "out": out.getvalue()}))
"""


def _probe(argv, cwd=ROOT):
    r = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(argv)],
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "argv",
    [None, ["--version"], ["--help"], ["check", "--help"], ["run", "--help"], ["serve", "--help"]],
    ids=["import", "version", "help", "check-help", "run-help", "serve-help"],
)
def test_help_and_version_import_neither_pinocchio_nor_viser(argv):
    result = _probe(argv)
    assert result["code"] in (0, None)
    assert result["heavy"] == []


def test_version_is_printed():
    from pendant import __version__

    assert _probe(["--version"])["out"].strip() == f"pendant {__version__}"


@pytest.mark.parametrize("robot", ["ur5", "irb120", "kr6_r900"])
def test_check_of_a_closed_form_arm_imports_no_pinocchio(tmp_path, robot):
    """A check of a UR or spherical-wrist arm without a cell: joint and Cartesian points,
    PTP and LIN (single-pose IK, a path, every check), without Pinocchio or coal."""
    program = tmp_path / "p.pnd"
    program.write_text(
        f"ROBOT {robot}\n"
        "TOOL tool0 X(0, 0, 50, 0, 0, 0)\n"
        "POINT a = X(350, 0, 350, 0, 0, 180)\n"
        "POINT b = X(350, 100, 300, 0, 0, 180)\n"
        "PTP a\n"
        "LIN b v=100mm/s\n"
    )
    result = _probe(["check", str(program)])
    assert result["code"] == 0, result
    assert result["heavy"] == []


def test_check_of_a_numeric_arm_or_in_a_cell_imports_pinocchio_and_never_viser(tmp_path):
    program = tmp_path / "p.pnd"
    program.write_text("ROBOT panda\nPOINT h = J(0, -45, 0, -135, 0, 90, 45)\nPTP h\n")
    result = _probe(["check", str(program)])
    assert result["code"] == 0
    assert "pinocchio" in result["heavy"]
    assert "viser" not in result["heavy"] and "trimesh" not in result["heavy"]


def test_every_public_name_resolves():
    import pendant

    assert sorted(pendant.__all__) == pendant.__all__
    for name in pendant.__all__:
        assert getattr(pendant, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        pendant.nothing  # noqa: B018


def test_check_does_without_importlib_metadata(tmp_path):
    """Finding example-robot-data's meshes and URDFs costs no ``import importlib.metadata``
    (15 ms of every check), and finds the folder importlib.metadata would."""
    program = tmp_path / "p.pnd"
    program.write_text("ROBOT ur5\nPOINT h = J(0, -90, 90, -90, -90, 0)\nPTP h\n")
    probe = (
        "import contextlib, io, sys\n"
        "from pendant.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    code = main(['check', sys.argv[1]])\n"
        "print(code, 'importlib.metadata' in sys.modules)\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", probe, str(program)],
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["0", "False"]

    from importlib import metadata

    from pendant.kinematics import catalog

    share = catalog._example_robot_data_share()
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        assert share is None
        return
    assert share == Path(str(dist.locate_file("cmeel.prefix/share")))


def test_main_leaves_the_garbage_collector_as_it_found_it(tmp_path):
    """The collector is off while the command's modules are imported, and on again for the
    check itself, unless it was off before."""
    import gc

    from pendant.cli import main

    program = tmp_path / "p.pnd"
    program.write_text("ROBOT ur5\nPOINT h = J(0, -90, 90, -90, -90, 0)\nPTP h\n")
    was = gc.isenabled()
    try:
        for on in (True, False):
            (gc.enable if on else gc.disable)()
            assert main(["check", str(program)]) == 0
            assert gc.isenabled() is on
            with pytest.raises(SystemExit):
                main(["check", "--help"])
            assert gc.isenabled() is on
    finally:
        (gc.enable if was else gc.disable)()


def test_a_command_runs_numpy_with_one_blas_thread_unless_told_otherwise(tmp_path):
    probe = (
        "import os, sys\n"
        "from pendant.cli import main\n"
        "try:\n"
        "    main(['robots'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "import numpy\n"
        "print(os.environ.get('OPENBLAS_NUM_THREADS'))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    for given, expected in ((None, "1"), ("2", "2")):
        if given is not None:
            env["OPENBLAS_NUM_THREADS"] = given
        r = subprocess.run(
            [sys.executable, "-c", probe],
            capture_output=True,
            text=True,
            check=False,
            cwd=ROOT,
            env=env,
            timeout=120,
        )
        assert r.returncode == 0, r.stderr
        assert r.stdout.split()[-1] == expected
