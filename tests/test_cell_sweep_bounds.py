"""The sweep's speed bounds made tighter (issue #12's bar again): a point moves at its
distance from a joint's axis (measured over the hull's vertices), and a joint turning about
an axis fixed in the cell does not bring a geometry closer to a fixed box it stays over (a
robot turning on its table). Each bound is checked by property against coal's distances,
and the sweeps that rest on them against every configuration of densely sampled motions, in
random cells: no contact missed, no margin crossed unseen, the smallest clearance within
its tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from pendant import Robot
from pendant.transforms import transform_from_xyz_abc
from pendant.workcell import CellObject, CellSpec, Shape
from pendant.workcell.collision import CLEARANCE_TOLERANCE, CONTACT_TOLERANCE, CollisionModel

GJK = 1e-5
"""[m] coal's answers depend on its warm start by ~1e-6 m (as tests/test_collision.py)."""


def box(name, size, xyz, abc=(0.0, 0.0, 0.0)) -> CellObject:
    T = transform_from_xyz_abc(*xyz, *np.radians(abc))
    return CellObject(name, Shape("box", size=size), T)


def random_cell(rng, robot: Robot) -> CellSpec:
    """A table under the arm (turned about the vertical by a random angle, or tilted a
    little: then the fixed axis does not count), and boxes around it, some turned."""
    reach = 0.9  # [m] about the UR5's, IRB 120's and KR 6's
    tilt = (0.0, 0.0) if rng.random() < 0.7 else tuple(rng.uniform(-3, 3, 2))
    table = box(
        "table",
        (rng.uniform(1.0, 2.0), rng.uniform(1.0, 2.0), 0.04),
        (rng.uniform(-0.2, 0.3), rng.uniform(-0.2, 0.2), -0.021),
        (rng.uniform(-180, 180), *tilt),
    )
    objects = [table]
    for k in range(int(rng.integers(2, 6))):
        r, a = rng.uniform(0.45, 1.0) * reach, rng.uniform(-np.pi, np.pi)
        abc = (0.0, 0.0, 0.0) if rng.random() < 0.5 else tuple(rng.uniform(-180, 180, 3))
        objects.append(
            box(
                f"box{k}",
                tuple(rng.uniform(0.05, 0.3, 3)),
                (r * np.cos(a), r * np.sin(a), rng.uniform(0.05, 1.0)),
                abc,
            )
        )
    return CellSpec(objects=tuple(objects), margin=0.01)


@pytest.fixture(scope="module")
def robots():
    return {name: Robot.load(name) for name in ("ur5", "irb120", "kr6_r900")}


def test_a_ur5_turning_on_its_table_keeps_its_shoulders_distance(ur5):
    """Joint 1 turns about the vertical, over the table for the shoulder and the upper arm
    whatever the other joints do: their weights for it are 0, and indeed the distance does
    not change (to GJK's tolerance) as joint 1 turns."""
    model = CollisionModel.build(
        ur5, CellSpec(objects=(box("table", (1.6, 1.6, 0.04), (0.2, 0, -0.02)),))
    )
    weights = dict(zip(model.pairs, model.speed_weights, strict=True))
    assert weights[("shoulder_link", "table")][0] == 0.0
    assert weights[("upper_arm_link", "table")][0] == 0.0
    assert weights[("forearm_link", "table")][0] > 0.5  # it reaches past the table's edge
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = ur5.home + rng.uniform(-1.0, 1.0, 6)
        d = model.distances(q).per_pair
        for turn in rng.uniform(-np.pi, np.pi, 4):
            e = model.distances(q + np.array([turn, 0, 0, 0, 0, 0])).per_pair
            for pair in (("shoulder_link", "table"), ("upper_arm_link", "table")):
                if d[pair] > 0:
                    assert e[pair] == pytest.approx(d[pair], abs=GJK)


def test_a_table_too_small_or_tilted_does_not_count(ur5):
    small = CollisionModel.build(
        ur5, CellSpec(objects=(box("table", (0.9, 0.9, 0.04), (0.2, 0, -0.02)),))
    )
    tilted = CollisionModel.build(
        ur5, CellSpec(objects=(box("table", (1.6, 1.6, 0.04), (0.2, 0, -0.02), (0, 0.01, 0)),))
    )
    for model in (small, tilted):
        weights = dict(zip(model.pairs, model.speed_weights, strict=True))
        assert weights[("upper_arm_link", "table")][0] > 0.4


@pytest.mark.parametrize("name", ["ur5", "irb120", "kr6_r900"])
def test_the_tighter_speed_bounds_hold_in_random_cells(name, robots):
    """No pair's distance changes along a straight joint motion by more than its weights
    times |Δq|, in random cells, over random motions (some of one joint only: the bound of
    each joint on its own)."""
    robot = robots[name]
    rng = np.random.default_rng(11)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    checked = 0
    for _ in range(6):
        model = CollisionModel.build(robot, random_cell(rng, robot))
        W = model.speed_weights
        for _ in range(25):
            q0 = np.clip(robot.home + rng.uniform(-1.2, 1.2, robot.dof), lo, hi)
            mask = (
                rng.integers(0, 2, robot.dof)
                if rng.random() < 0.5
                else np.eye(robot.dof)[rng.integers(robot.dof)]
            )
            q1 = np.clip(q0 + rng.uniform(-0.6, 0.6, robot.dof) * mask, lo, hi)
            # pair by pair of geometries (a link of the IRB 120 or KR 6 has several)
            d0 = np.array([model.closest_of(q0, [k])[0] for k in range(len(model.pairs))])
            d1 = np.array([model.closest_of(q1, [k])[0] for k in range(len(model.pairs))])
            bound = W @ np.abs(q1 - q0)
            both = (d0 > 0) & (d1 > 0)  # signed depths inside are EPA's estimates
            assert np.all(np.abs(d1 - d0)[both] <= bound[both] + GJK), [
                (model.pairs[k], d0[k], d1[k], bound[k])
                for k in np.flatnonzero(both & (np.abs(d1 - d0) > bound + GJK))
            ]
            checked += int(both.sum())
    assert checked > 1000


def _dense(model: CollisionModel, Q: np.ndarray, per_interval: int):
    """Every pair at `per_interval` configurations of each interval of the polyline `Q`:
    (their fractional rows, the smallest distance to an object at each)."""
    rows, cell = [], []
    for i in range(len(Q) - 1):
        for t in np.linspace(0.0, 1.0, per_interval, endpoint=i == len(Q) - 2):
            rows.append(i + t)
            cell.append(model.distances(Q[i] + t * (Q[i + 1] - Q[i])).cell_distance)
    return np.array(rows), np.array(cell)


@pytest.mark.parametrize("name", ["ur5", "irb120"])
def test_sweeps_in_random_cells_agree_with_every_configuration_checked(name, robots):
    """The sweep against the plain check of every configuration of densely sampled motions
    (PTP chords and polylines of a few samples), in random cells: where a sample comes
    within the margin, the sweep stops there or before; where the sweep is clear, no sample
    is within the margin, and its smallest clearance is within the tolerance of theirs (a
    distance computed on the motion: not above the samples' smallest by more than the
    tolerance, nor below the truth)."""
    robot = robots[name]
    rng = np.random.default_rng(23)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    clear = stopped = 0
    for _ in range(5):
        cell = random_cell(rng, robot)
        model = CollisionModel.build(robot, cell)
        for _ in range(8):
            n = int(rng.choice([2, 2, 4, 7]))
            start = np.clip(robot.home + rng.uniform(-1.0, 1.0, robot.dof), lo, hi)
            Q = [start]
            for _ in range(n - 1):
                Q.append(np.clip(Q[-1] + rng.uniform(-0.5, 0.5, robot.dof), lo, hi))
            Q = np.array(Q)
            r = model.sweep_clearance(Q, cell.margin)
            rows, cell_d = _dense(model, Q, 121 if n == 2 else 41)
            within = np.flatnonzero(cell_d <= cell.margin - GJK)
            if r.clear:
                clear += 1
                assert len(within) == 0, (rows[within[0]], cell_d[within[0]])
                if np.isfinite(r.closest):
                    assert r.closest - CLEARANCE_TOLERANCE <= cell_d.min() + GJK
                    assert r.closest >= cell_d.min() - CLEARANCE_TOLERANCE - GJK
                continue
            stopped += 1
            if len(within):
                assert r.contact <= rows[within[0]] + 1e-9
            # where it stopped, some pair is within its margin (or the arm touches itself)
            i = min(int(r.contact), len(Q) - 2)
            q = Q[i] + (r.contact - i) * (Q[i + 1] - Q[i])
            c = model.distances(q)
            assert c.cell_distance <= cell.margin + CONTACT_TOLERANCE + GJK or (
                c.distance <= CONTACT_TOLERANCE + GJK
            )
    assert clear >= 5 and stopped >= 3, (clear, stopped)
