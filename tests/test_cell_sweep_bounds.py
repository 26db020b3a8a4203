"""The sweep's speed bounds made tighter (issue #12's bar again): a point moves at its
distance from a joint's axis (measured over the hull's vertices), and a joint turning about
an axis fixed in the cell does not bring a geometry closer to a fixed box it stays over (a
robot turning on its table). Each bound is checked by property against coal's distances,
and the sweeps that rest on them against every configuration of densely sampled motions, in
random cells: no contact missed, no margin crossed unseen, the smallest clearance within
its tolerance."""

from __future__ import annotations

from pathlib import Path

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


def test_a_slab_table_bounds_its_pair_from_below(ur5):
    """The upper arm over the table: its distance is a function of joint 2 alone, and the
    slab table's bound over a motion's angles is below every distance on the motion (and
    within two centimetres of the smallest: a cell more on either side, 0.7 degrees each,
    where the arm may dip 6 mm per cell)."""
    cell = CellSpec(objects=(box("table", (1.6, 1.6, 0.04), (0.2, 0, -0.02)),), margin=0.01)
    model = CollisionModel.build(ur5, cell)
    k = model.pairs.index(("upper_arm_link", "table"))
    assert model.slab_bounded == (k,)
    rng = np.random.default_rng(7)
    for _ in range(60):
        q0 = ur5.home + rng.uniform(-2.5, 2.5, 6)
        q1 = q0 + rng.uniform(-0.8, 0.8, 6)
        Q = np.array([q0, q1])
        bound = model.slab_bound(k, Q)
        d = [model.closest_of(q0 + s * (q1 - q0), [k])[0] for s in np.linspace(0, 1, 81)]
        assert bound <= min(d) + 1e-9
        if np.isfinite(bound):
            assert bound >= min(d) - 0.02
    # motions of joint 2 across 0 and across a whole turn's multiples: the table's cells
    # wrapped around its ends
    j2 = 1
    for start in (-0.004, 0.0, 0.003, 2 * np.pi - 0.002, -2 * np.pi + 0.001, 4 * np.pi):
        for span in (0.001, 0.02, 0.3):
            q0 = ur5.home.copy()
            q0[j2] = start
            q1 = q0.copy()
            q1[j2] = start + span
            Q = np.array([q0, q1])
            bound = model.slab_bound(k, Q)
            d = [model.closest_of(q0 + s * (q1 - q0), [k])[0] for s in np.linspace(0, 1, 41)]
            assert bound <= min(d) + 1e-9, (start, span)


def _dense_findings(model, plan, margin):
    """Per line, the smallest distance to an object over every configuration of its motion
    densely sampled (a PTP's chord at 65 points, a LIN's or CIRC's every sample), and the
    smallest of the arm's own pairs: the plain check, sample by sample."""
    from pendant.motion import PtpTrajectory, Trajectory

    out = {}
    for seg in plan.segments:
        m = seg.motion
        if isinstance(m, PtpTrajectory):
            Q = [m.q_start + s * (m.q_target - m.q_start) for s in np.linspace(0, 1, 65)]
        elif isinstance(m, Trajectory):
            Q = list(m.q)
        else:
            continue
        cs = [model.distances(q) for q in Q]
        out[seg.line] = (min(c.cell_distance for c in cs), min(c.distance for c in cs))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_programs_in_random_cells_find_what_every_sample_checked_finds(seed, ur5, tmp_path):
    """Generated programs (benchmarks/check_speed.py's kind: PTP, LIN, CIRC, WAIT) in random
    cells: a line whose samples come within the margin has a 'clearance' or 'collision'
    finding, a line with a 'collision' has a sample within the contact tolerance of its
    first contact (or deeper), a line without either keeps every sample clear; the
    program's smallest clearance is within its tolerance of the samples' smallest."""
    import importlib.util

    from pendant.execution import plan_program
    from pendant.language import load_program

    spec = importlib.util.spec_from_file_location(
        "check_speed", Path(__file__).resolve().parent.parent / "benchmarks" / "check_speed.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    rng = np.random.default_rng(100 + seed)
    # a table under the arm, at a random height (some programs graze or cross it), boxes
    objects = [box("table", (1.6, 1.6, 0.04), (0.2, 0.0, rng.uniform(-0.05, 0.012) - 0.02))]
    for k in range(4):
        a = rng.uniform(-np.pi, np.pi)
        r = rng.uniform(0.45, 0.8)
        objects.append(
            box(f"box{k}", (0.2, 0.2, 0.2), (r * np.cos(a), r * np.sin(a), rng.uniform(0.1, 0.6)))
        )
    lines = ["margin = 10"]
    for o in objects:
        T = o.pose
        lines += [
            "[[object]]",
            f'name = "{o.name}"',
            'shape = "box"',
            f"size = [{', '.join(f'{v * 1e3:.3f}' for v in o.shape.size)}]",
            f"pose = [{T[0, 3] * 1e3:.3f}, {T[1, 3] * 1e3:.3f}, {T[2, 3] * 1e3:.3f}, 0, 0, 0]",
        ]
    (tmp_path / "cell.toml").write_text("\n".join(lines) + "\n")
    text = bench.make_program(seed, 30).replace("ROBOT ur5\n", "ROBOT ur5\nCELL cell.toml\n", 1)
    path = tmp_path / "p.pnd"
    path.write_text(text)
    plan = plan_program(load_program(path), ur5)
    model = CollisionModel.for_cell(ur5, plan.cell)
    margin = plan.cell.margin
    dense = _dense_findings(model, plan, margin)
    codes: dict[int, set[str]] = {}
    for f in plan.findings:
        codes.setdefault(f.line, set()).add(f.code)
    for line, (cell_d, own_d) in dense.items():
        found = codes.get(line, set())
        if cell_d <= margin - GJK or own_d <= -GJK:
            assert found & {"clearance", "collision"}, (line, cell_d, own_d, found)
        if not found & {"clearance", "collision"}:
            assert cell_d > margin - GJK and own_d > -GJK, (line, cell_d, own_d)
    clear = [d for line, (d, _) in dense.items() if not codes.get(line, set()) & {"collision"}]
    if plan.clearance is not None and plan.clearance.distance > 0 and clear:
        assert plan.clearance.distance - CLEARANCE_TOLERANCE <= min(clear) + GJK
