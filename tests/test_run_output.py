"""`pendant run --headless`: the CSV's `t` strictly increases on every example program (the
end of the program is not written twice) while WAITs and PTPs, stored compactly, still give
rows on the grid of `--rate`; the plot draws what ran, and marks where and why it stopped."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from pendant import cli, plots
from pendant.check import check_program

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = sorted((ROOT / "programs").glob("*.pnd"))


def read_t_and_line(path: Path) -> tuple[np.ndarray, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    return np.array([float(r[0]) for r in rows]), np.array([int(r[1]) for r in rows])


@pytest.mark.parametrize("rate", [None, 60.0])
@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_csv_time_strictly_increases_on_the_grid_of_the_rate(path, rate, tmp_path, capsys):
    out = tmp_path / "traj.csv"
    args = ["run", str(path), "--headless", "--csv", str(out)]
    if rate is not None:
        args += ["--rate", str(rate)]
    status = cli.main(args)
    err = capsys.readouterr().err
    assert status in (0, 1), err
    t, line = read_t_and_line(out)
    assert len(t) >= 2 and t[0] == 0.0
    assert np.all(np.diff(t) > 0), t[np.flatnonzero(np.diff(t) <= 0)]
    dt = 1.0 / (rate or 250.0)
    # every row but the last is a whole number of periods from the start (6 decimals
    # written: 1e-6 s), the last is at most one period after the one before
    k = t[:-1] / dt
    np.testing.assert_allclose(k, np.round(k), atol=2e-6 / dt)
    assert 0 < t[-1] - t[-2] <= dt + 1e-6
    # rows one period apart, but inside a WAIT (its first and last rows only)
    report = check_program(path)
    waits = {
        i + 1 for i, text in enumerate(path.read_text().splitlines()) if "WAIT" in text.upper()
    }
    steps = np.diff(t[:-1])
    gaps = steps > dt + 1e-6
    assert set(line[1:-1][gaps]) <= waits, (line[1:-1][gaps], waits)
    if status == 0:
        assert t[-1] == pytest.approx(report.cycle_time_s, abs=1e-6)


def test_a_long_csv_keeps_its_last_row_once_across_blocks(tmp_path, capsys):
    """The rows are written in blocks: the end of the program, a rounding error after the
    last period, replaces the last row even when a block was written just before."""
    from pendant.check import commands

    out = tmp_path / "traj.csv"
    old = commands._CsvRows.BLOCK
    try:
        commands._CsvRows.BLOCK = 7
        status = cli.main(
            ["run", str(ROOT / "programs" / "weld_ur5.pnd"), "--headless", "--csv", str(out)]
        )
    finally:
        commands._CsvRows.BLOCK = old
    assert status == 0, capsys.readouterr().err
    t, _ = read_t_and_line(out)
    assert np.all(np.diff(t) > 0)


@pytest.fixture
def figures(monkeypatch):
    """The figures pendant run draws, kept to be inspected."""
    made = []
    real = plots.trajectory_figure

    def keep(*args, **kwargs):
        fig = real(*args, **kwargs)
        made.append(fig)
        return fig

    monkeypatch.setattr(plots, "trajectory_figure", keep)
    return made


def test_the_plot_draws_what_ran_and_marks_where_it_stopped(tmp_path, capsys, figures):
    out, png = tmp_path / "abcd.csv", tmp_path / "abcd.png"
    program = ROOT / "programs" / "textbook_abcd.pnd"
    status = cli.main(["run", str(program), "--headless", "--csv", str(out), "--plot", str(png)])
    err = capsys.readouterr().err
    assert status == 1 and "stopped before line 30" in err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    t, _ = read_t_and_line(out)
    (fig,) = figures
    data = [ln for ax in fig.axes for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert data, "no data lines"
    for ln in data:  # the data ends where the CSV ends (0.816 s), not at the 41 s planned
        assert max(ln.get_xdata()) == pytest.approx(t[-1], abs=1e-6)
    assert fig.axes[-1].get_xlim()[1] < 1.1 * t[-1]
    labels = [txt.get_text().strip() for ax in fig.axes for txt in ax.texts]
    assert "stopped: joint-acceleration at line 30" in labels
    # the vertical line at that time, on every axis
    marks = [
        ln
        for ax in fig.axes
        for ln in ax.get_lines()
        if ln.get_label() == "_stopped"
        and list(ln.get_xdata()) == pytest.approx([t[-1], t[-1]], abs=1e-6)
    ]
    assert len(marks) == len(fig.axes)


def test_a_program_that_ran_to_its_end_has_no_stop_mark(tmp_path, capsys, figures):
    png = tmp_path / "demo.png"
    status = cli.main(
        ["run", str(ROOT / "programs" / "demo_ur5.pnd"), "--headless", "--plot", str(png)]
    )
    assert status == 0, capsys.readouterr().err
    (fig,) = figures
    assert not any(ax.texts for ax in fig.axes)
    cycle = check_program(ROOT / "programs" / "demo_ur5.pnd").cycle_time_s
    xs = [max(ln.get_xdata()) for ln in fig.axes[0].get_lines() if len(ln.get_xdata()) > 2]
    assert xs and all(x == pytest.approx(cycle, abs=1e-6) for x in xs)
