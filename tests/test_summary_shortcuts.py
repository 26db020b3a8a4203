"""What a check's summary of a LIN or CIRC computes only where its findings take it from (issue
#15), with the trajectory's findings, bit for bit:

* sigma_min: a bound from a neighbouring sample's value (Weyl: sigma_min moves by at most
  ||J1 - J2||_F) skips the samples far above the threshold; where it is under the threshold
  (or exactly singular), the numbers are sigma_min_of's, on every shipped robot, near its
  singularities;
* the deviation between samples: FK at the joint midpoints only where the bound is over the
  tolerance (not a tenth of it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pendant import Robot
from pendant.motion import MotionOptions, cartesian, circ_motion, lin_motion
from pendant.motion.checks import SCREEN_STRIDE, sigma_min_of, sigma_min_screened
from pendant.transforms import transform_from_xyz_abc

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.toml"))


def _sweeps(robot: Robot, rng) -> list[np.ndarray]:
    """Joint-space lines of 400 samples: each joint from -pi to pi (rad or m, past the limits)
    from home (an arm straightens, a wrist lines up: the classic singularities), and random
    lines within the limits."""
    lo, hi = robot.lower_limits, robot.upper_limits
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    out = []
    s = np.linspace(0.0, 1.0, 400)[:, None]
    for i in range(robot.dof):
        a, b = robot.home.copy(), robot.home.copy()
        a[i], b[i] = -np.pi, np.pi
        out.append(a + s * (b - a))
    for _ in range(4):
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        out.append(a + s * (b - a))
    return out


@pytest.mark.parametrize("name", SHIPPED)
def test_screened_sigma_is_exact_wherever_it_is_under_the_threshold(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(15)
    exact_all, skipped = [], 0
    for q in _sweeps(robot, rng):
        _, J = robot.sample(q)
        exact = sigma_min_of(J)
        exact_all.append(exact)
        levels = (0.0, 0.02, *np.quantile(exact, [0.1, 0.5, 0.9]))
        for level in levels:
            screened = sigma_min_screened(J, level)
            under = exact <= max(level, 1e-9) + 1e-6
            # bit for bit where it can matter: under the level (and a margin), or singular
            np.testing.assert_array_equal(screened[under], exact[under])
            # elsewhere a value over the level, never over the true one
            assert (screened[~under] > max(level, 1e-9)).all()
            assert (screened <= exact + 1e-9).all()
            skipped += int((screened != exact).sum())
    exact_all = np.concatenate(exact_all)
    assert (exact_all < 0.02).any(), "the sweeps must pass near a singularity"
    assert skipped > 0, "the bound must skip samples"


def test_screening_skips_most_samples_away_from_singularities(ur5, monkeypatch):
    calls = []
    real = sigma_min_of

    def counted(J):
        calls.append(len(J))
        return real(J)

    monkeypatch.setattr("pendant.motion.checks.sigma_min_of", counted)
    q = ur5.home + np.linspace(0.0, 0.2, 1000)[:, None] * np.array([1, 0.5, -0.5, 0.3, 0, 0])
    _, J = ur5.sample(q)
    assert real(J).min() > 0.05  # away from singularities
    calls.clear()
    sigma_min_screened(J, 0.02)
    assert sum(calls) <= 1000 // SCREEN_STRIDE + 2


@pytest.mark.parametrize("name", SHIPPED)
def test_a_summary_finds_the_stretches_its_trajectory_finds(name, monkeypatch):
    """A LIN of each robot checked with the threshold at quantiles of its own sigma_min:
    stretches under it start, end and are worst where the trajectory's are, whole and in
    chunks."""
    robot = Robot.load(name)
    q0 = robot.home.copy()
    T1 = robot.fk(q0).copy()
    T1[:3, 3] += [0.0, 0.08, -0.03] if robot.dof >= 3 else [0.0, 0.05, 0.0]
    sigma = lin_motion(robot, q0, T1, speed=0.05, acceleration=0.5).trajectory().sigma_min
    found = 0
    for level in np.quantile(sigma, [0.05, 0.3, 0.7]):
        opt = MotionOptions(singularity_threshold=float(level))

        def make(opt=opt):
            return lin_motion(robot, q0, T1, speed=0.05, acceleration=0.5, options=opt)

        for chunk in (10**9, 97):
            monkeypatch.setattr(cartesian, "SOLVE_CHUNK", chunk)
            monkeypatch.setattr(cartesian, "CHECK_CHUNK", chunk)
            full = make().trajectory().summary()
            light = make().summary()
            assert light.findings == full.findings
            assert light.duration == full.duration
            np.testing.assert_array_equal(light.q_end, full.q_end)
            found += sum(f.code == "singularity" for f in full.findings)
    if np.ptp(sigma) > 0:
        assert found > 0


@pytest.mark.parametrize("chunk", [10**9, 97])
@pytest.mark.parametrize("kind", ["LIN", "CIRC"])
def test_a_summary_finds_the_deviation_its_trajectory_finds(ur5, kind, chunk, monkeypatch):
    """Tolerances from far under the deviation between samples to far over it: the same
    finding (and number) or none, whole and in chunks."""
    monkeypatch.setattr(cartesian, "SOLVE_CHUNK", chunk)
    monkeypatch.setattr(cartesian, "CHECK_CHUNK", chunk)
    q0 = ur5.ik(
        transform_from_xyz_abc(0.45, -0.5, 0.3, 0.0, 0.0, np.pi),
        np.radians([-60, -90, 90, -90, -90, 0]),
    )
    T1 = transform_from_xyz_abc(0.45, 0.5, 0.3, 0.0, 0.0, np.pi)
    Tv = transform_from_xyz_abc(0.6, 0.0, 0.3, 0.0, 0.0, np.pi)
    codes = set()
    for tol in np.geomspace(1e-9, 1e-3, 13):
        opt = MotionOptions(path_tolerance=float(tol), dt=0.002)

        def make(opt=opt):
            if kind == "LIN":
                return lin_motion(ur5, q0, T1, speed=1.0, acceleration=5.0, options=opt)
            return circ_motion(ur5, q0, Tv, T1, speed=1.0, acceleration=5.0, options=opt)

        full = make().trajectory()
        light = make().summary()
        assert light.findings == full.summary().findings
        codes |= {(f.code, tol) for f in full.findings if f.code == "path-deviation"}
    found = {tol for _, tol in codes}
    assert 0 < len(found) < 13  # some tolerances over the deviation, some under
