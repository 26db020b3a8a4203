"""The chapter's worked example (figures 3.6 and 3.7): the RR arm moving its TCP at constant
speed along A(2,0) -> B(eps,0) -> C(0,eps) -> D(0,2), a little inside the singular poses."""

from __future__ import annotations

import numpy as np
import pytest

from pendant.plots import plot_trajectory
from pendant.textbook import abcd_points, abcd_trajectory, rr_joint_rates_eq_3_15

SNAPSHOTS = __import__("pathlib").Path(__file__).parent / "snapshots"


@pytest.fixture(scope="module")
def traj(rr_planar):
    return abcd_trajectory(rr_planar)


def test_the_tcp_visits_a_b_c_d_on_straight_lines(traj):
    pts = abcd_points()
    for k, p in enumerate(pts):
        assert np.linalg.norm(traj.tcp_position - p, axis=1).min() < 1e-9, "ABCD"[k]
    assert traj.max_deviation < 1e-4


def test_joint_rates_equal_the_inverse_jacobian_of_eq_3_15(rr_planar, traj):
    """The rates of figure 3.7 against q_dot = J^-1 v, with J^-1 derived by hand (eq. 3.15
    with its sign corrected) and v from finite differences of the TCP path."""
    v = np.gradient(traj.tcp_position, traj.t, axis=0)[:, :2]
    expected = rr_joint_rates_eq_3_15(traj.q, v)
    # compare inside each segment (finite differences are one-sided at the corners)
    starts = list(traj.segment_starts) + [len(traj)]
    checked = 0
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        sl = slice(a + 3, b - 3)
        err = np.abs(traj.qd[sl] - expected[sl])
        scale = np.maximum(np.abs(expected[sl]), 1e-2)
        rel = err / scale
        assert np.max(rel) < 1e-2  # finite differences where the ramp starts and stops
        assert np.median(rel) < 1e-5
        checked += err.shape[0]
    assert checked > 0.9 * len(traj)


def test_rates_grow_without_bound_near_the_singular_poses(rr_planar, traj):
    speed = 0.1
    mid = len(traj) // 4  # in the middle of A -> B, far from both
    typical = np.abs(traj.qd[mid]).max()
    # just after A (stretched) and around B/C (folded) the rates are many times larger
    near_a = np.abs(traj.qd[:40]).max()
    seg2 = slice(traj.segment_starts[1], traj.segment_starts[2])
    near_bc = np.abs(traj.qd[seg2]).max()
    assert near_a > 5 * typical
    assert near_bc > 50 * typical
    assert typical < 2 * speed  # ~ v / l away from singularities


def test_the_approaches_to_the_singular_poses_are_flagged(traj):
    sing = [f for f in traj.findings if f.code == "singularity"]
    times = sorted(f.time for f in sing)
    t_end = traj.duration
    t_b = traj.t[traj.segment_starts[1]]
    t_c = traj.t[traj.segment_starts[2]]
    assert any(t < 0.1 for t in times), "near A"
    assert any(abs(t - t_b) < 0.3 for t in times), "near B"
    assert any(abs(t - t_c) < 0.3 for t in times), "near C"
    assert any(t > t_end - 0.1 for t in times), "near D"
    assert {f.line for f in sing} == {1, 2, 3}
    # and B -> C needs joint 1 faster than its limit
    assert any(f.code == "joint-velocity" and f.line == 2 for f in traj.findings)


def test_figure_3_7_is_drawn(rr_planar, traj, tmp_path):
    out = plot_trajectory(rr_planar, traj, tmp_path / "fig37.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    SNAPSHOTS.mkdir(exist_ok=True)
    (SNAPSHOTS / "fig37_abcd.png").write_bytes(data)
