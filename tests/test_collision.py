"""The robot-in-cell collision model (pendant.workcell.collision): distances against known
answers, the UR5 over a table, self-collision of a folded UR5, the excluded pairs, the tool's
shape, and the thin sheet that a sampled check would miss (conservative advancement)."""

from __future__ import annotations

import math
from importlib import metadata
from pathlib import Path

import coal
import numpy as np
import pytest

from pendant.kinematics import Robot
from pendant.workcell import CellObject, CellSpec, Shape, ToolShape
from pendant.workcell.collision import CONTACT_TOLERANCE, TOOL, CollisionModel

DEG = math.pi / 180
WRIST_LINKS = {"wrist_1_link", "wrist_2_link", "wrist_3_link", "ee_link"}


def at(x, y, z, R=None) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    if R is not None:
        T[:3, :3] = R
    return T


DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing down

TABLE = CellObject("table", Shape("box", size=(0.8, 1.2, 0.04)), at(0.5, 0.0, -0.02))
"""A table whose top is the base's plane z = 0 (the base stands on it)."""
ON_TABLE = (("base_link", "table"),)


@pytest.fixture(scope="module")
def ur5() -> Robot:
    return Robot.load("ur5")


@pytest.fixture(scope="module")
def table_cell(ur5) -> CollisionModel:
    return CollisionModel.build(ur5, CellSpec(objects=(TABLE,), allowed_pairs=ON_TABLE))


def test_sphere_against_box_is_the_analytic_distance(ur5):
    """A sphere (radius 0.1) on tool0 and a box beside it: the distance is the gap between
    the sphere and the box's face, and, pushed in, minus the depth."""
    q = ur5.home
    p = ur5.frame_pose(q, "tool0")[:3, 3]
    sphere = ToolShape("tool0", Shape("sphere", radius=0.1), np.eye(4))
    for gap, expected in ((0.5, 0.4), (0.25, 0.15), (0.12, 0.02), (0.05, -0.05)):
        box = CellObject("box", Shape("box", size=(0.2, 0.3, 0.3)), at(*(p + (gap + 0.1, 0, 0))))
        cm = CollisionModel.build(ur5, CellSpec(objects=(box,), tool=sphere))
        c = cm.distances(q)
        assert c.per_pair[(TOOL, "box")] == pytest.approx(expected, abs=1e-6)
        assert cm.collides(q) == (expected <= 0) or c.pair != (TOOL, "box")


def test_ur5_over_a_table(ur5, table_cell):
    home = table_cell.distances(ur5.home)
    assert home.distance > 0.0 and not home.collides
    assert not table_cell.collides(ur5.home)
    # the flange 20 mm below the table's top: the wrist is in the table
    q = ur5.ik(at(0.45, 0.1, -0.02, DOWN))
    c = table_cell.distances(q)
    assert c.collides and table_cell.collides(q)
    assert "table" in c.pair and set(c.pair) & WRIST_LINKS, c.pair
    assert c.penetration > 0.01
    assert c.penetration == pytest.approx(-c.distance)
    assert (c.cell_pair, c.cell_distance) == (c.pair, c.distance)


def test_the_base_on_the_table_is_not_checked_and_allowed_pairs_are_not_either(ur5):
    cm = CollisionModel.build(ur5, CellSpec(objects=(TABLE,)))
    # no joint moves the base: it stands where it is mounted, on the table
    assert ("base_link", "table") not in cm.pairs
    assert cm.excluded[("base_link", "table")] == "fixed to the base"
    assert ("shoulder_link", "table") in cm.pairs
    allowed = CollisionModel.build(
        ur5, CellSpec(objects=(TABLE,), allowed_pairs=(("shoulder_link", "table"),))
    )
    assert ("shoulder_link", "table") not in allowed.pairs
    assert allowed.excluded[("shoulder_link", "table")] == "allowed"


def test_self_collision_of_a_folded_ur5(ur5):
    cm = CollisionModel.build(ur5)
    assert not cm.collides(ur5.home) and cm.distances(ur5.home).distance > 0
    folded = np.array([0, -90, 175, -90, -90, 0]) * DEG  # the forearm folded onto the upper arm
    c = cm.distances(folded)
    assert cm.collides(folded) and c.collides
    assert "upper_arm_link" in c.pair and c.penetration > 0.01


def test_adjacent_links_are_not_checked(ur5):
    cm = CollisionModel.build(ur5)
    chain = ["base_link", "shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link"]
    for a, b in zip(chain, chain[1:], strict=False):
        assert cm.excluded[(a, b)] == "adjacent"
        assert (a, b) not in cm.pairs and (b, a) not in cm.pairs
    assert ("base_link", "upper_arm_link") in cm.pairs  # not adjacent: checked


def test_robot_toml_collision_exclusions(tmp_path, ur5):
    (tmp_path / "robot.toml").write_text(
        f'urdf = "{ur5.urdf_path}"\ntcp_frame = "tool0"\nhome = [0, -90, 90, -90, -90, 0]\n'
        '[collision]\nallowed = [["upper_arm_link", "wrist_1_link"]]\n',
        encoding="utf-8",
    )
    robot = Robot.load(tmp_path)
    assert robot.collision_allowed == (("upper_arm_link", "wrist_1_link"),)
    cm = CollisionModel.build(robot)
    assert ("upper_arm_link", "wrist_1_link") not in cm.pairs
    assert cm.excluded[("upper_arm_link", "wrist_1_link")] == "allowed"


def test_bad_robot_toml_collision_table_is_refused(tmp_path, ur5):
    from pendant.errors import RobotLoadError

    (tmp_path / "robot.toml").write_text(
        f'urdf = "{ur5.urdf_path}"\n[collision]\nallowed = ["upper_arm_link"]\n', encoding="utf-8"
    )
    with pytest.raises(RobotLoadError, match="collision"):
        Robot.load(tmp_path)


def test_the_tool_shape_rides_on_its_frame(ur5):
    """The flange 50 mm above the table, pointing down, with a 150 mm tool: the tool is
    100 mm into the table, while the arm alone is clear."""
    q = ur5.ik(at(0.45, 0.1, 0.05, DOWN))
    tool = ToolShape("tool0", Shape("cylinder", radius=0.02, length=0.15), at(0, 0, 0.075))
    bare = CollisionModel.build(ur5, CellSpec(objects=(TABLE,), allowed_pairs=ON_TABLE))
    assert not bare.collides(q)
    cm = CollisionModel.build(ur5, CellSpec(objects=(TABLE,), tool=tool, allowed_pairs=ON_TABLE))
    c = cm.distances(q)
    assert cm.collides(q) and c.pair == (TOOL, "table")
    # 100 mm past the top of a 40 mm table: the way out is 90 mm down through it
    assert c.per_pair[(TOOL, "table")] == pytest.approx(-0.09, abs=1e-4)
    T_tool = ur5.frame_pose(q, "tool0") @ tool.pose
    result = coal.DistanceResult()
    coal.distance(
        coal.Cylinder(0.02, 0.15),
        coal.Transform3s(T_tool[:3, :3], T_tool[:3, 3]),
        coal.Box(0.8, 1.2, 0.04),
        coal.Transform3s(TABLE.pose[:3, :3], TABLE.pose[:3, 3]),
        coal.DistanceRequest(),
        result,
    )
    assert c.per_pair[(TOOL, "table")] == pytest.approx(result.min_distance, abs=1e-9)
    # raised to 200 mm the tool clears the table by 50 mm
    high = ur5.ik(at(0.45, 0.1, 0.2, DOWN), q)
    assert cm.distances(high).per_pair[(TOOL, "table")] == pytest.approx(0.05, abs=1e-4)


def _sheet_model(ur5, q_mid, offset=0.0):
    """A 1 mm sheet (100 x 100 mm) across the path of wrist_3 at `q_mid`, its thin side
    along y; `offset` moves it along x."""
    p = ur5.frame_pose(q_mid, "wrist_3_link")[:3, 3]
    sheet = CellObject("sheet", Shape("box", size=(0.1, 0.001, 0.1)), at(p[0] + offset, p[1], p[2]))
    return CollisionModel.build(ur5, CellSpec(objects=(sheet,)))


def test_a_thin_sheet_between_two_samples_is_found(ur5):
    q0 = ur5.home + np.array([-25, 0, 0, 0, 0, 0]) * DEG
    q1 = ur5.home + np.array([25, 0, 0, 0, 0, 0]) * DEG
    q_mid = (q0 + q1) / 2
    cm = _sheet_model(ur5, q_mid)
    # both samples are clear: a check of the samples alone would pass
    assert not cm.collides(q0) and not cm.collides(q1)
    assert cm.distances(q0).cell_distance > 0.05 and cm.distances(q1).cell_distance > 0.05
    assert cm.collides(q_mid)
    ok, t = cm.swept_clear(q0, q1)
    assert not ok and 0.0 < t < 0.5
    # t is the first contact: at t the pair is within tolerance, a little before it is clear
    assert cm.distances(q0 + t * (q1 - q0)).cell_distance <= CONTACT_TOLERANCE + 1e-9
    assert cm.distances(q0 + (t - 0.01) * (q1 - q0)).cell_distance > 0
    # backwards, the first contact is from the other side
    ok_back, t_back = cm.swept_clear(q1, q0)
    assert not ok_back and 0.0 < t_back < 0.5
    # the same motion with the sheet out of the way is clear
    away = _sheet_model(ur5, q_mid, offset=0.5)
    assert away.swept_clear(q0, q1) == (True, None)


def test_swept_clear_with_a_margin(ur5, table_cell):
    q0 = ur5.home
    q1 = ur5.home + np.array([0, 75, 0, 0, 0, 0]) * DEG  # into the table
    ok, t = table_cell.swept_clear(q0, q1)
    assert not ok and 0.0 < t < 1.0
    ok_m, t_m = table_cell.swept_clear(q0, q1, margin=0.03)
    assert not ok_m and t_m < t  # the margin is reached before the contact
    at_t = table_cell.distances(q0 + t_m * (q1 - q0))
    assert at_t.cell_distance == pytest.approx(0.03, abs=1e-4)
    assert at_t.distance < 0.03  # the arm's own pairs closer than the margin do not count
    assert table_cell.swept_clear(q0, q0) == (True, None)


def test_swept_clear_agrees_with_dense_sampling(ur5, table_cell):
    """Random straight motions: where dense sampling finds a contact, swept_clear finds
    one no later; where swept_clear says clear, no sample collides."""
    rng = np.random.default_rng(7)
    for _ in range(15):
        q0 = ur5.home + rng.uniform(-0.6, 0.6, 6)
        q1 = ur5.home + rng.uniform(-0.6, 0.6, 6)
        if table_cell.collides(q0):
            continue
        ok, t = table_cell.swept_clear(q0, q1)
        hits = [s for s in np.linspace(0, 1, 201) if table_cell.collides(q0 + s * (q1 - q0))]
        if ok:
            assert not hits
        elif hits:
            assert t <= hits[0] + 1e-9


def test_a_tree_robot_with_locked_joints_builds(ur5):
    panda = Robot.load("panda")
    cm = CollisionModel.build(panda)
    assert cm.geometry_model.ngeoms > 0
    assert not cm.collides(panda.home)
    assert any("panda_hand" in p for p in cm.pairs)
    names = {n for p in cm.pairs for n in p}
    assert "panda_link1" in names


def test_object_named_like_a_link_is_refused(ur5):
    from pendant.errors import InvalidInputError

    clash = CellObject("forearm_link", Shape("sphere", radius=0.1), at(1, 1, 1))
    with pytest.raises(InvalidInputError, match="forearm_link"):
        CollisionModel.build(ur5, CellSpec(objects=(clash,)))


def test_sweep_along_samples_finds_the_sheet_in_the_right_interval(ur5):
    """A polyline of samples through the sheet, none touching it: the first contact is in
    the interval that the sweeps of one interval at a time find it in, at the same time;
    the samples stopped short of the sheet are clear."""
    q0 = ur5.home + np.array([-25, 0, 0, 0, 0, 0]) * DEG
    q1 = ur5.home + np.array([25, 0, 0, 0, 0, 0]) * DEG
    cm = _sheet_model(ur5, (q0 + q1) / 2)
    ts = np.array([0, 0.2, 0.35, 0.65, 0.8, 1])
    Q = q0 + ts[:, None] * (q1 - q0)  # all clear
    assert not any(cm.collides(q) for q in Q)
    ok, s = cm.sweep(Q)
    assert not ok
    i = int(s)
    assert i == 2  # from 0.35 to 0.65 of the way
    first = next(k for k in range(len(Q) - 1) if not cm.swept_clear(Q[k], Q[k + 1])[0])
    assert i == first
    assert s - i == pytest.approx(cm.swept_clear(Q[i], Q[i + 1])[1], abs=1e-3)
    assert cm.sweep(Q[: i + 1]) == (True, None)
    assert cm.sweep(Q[:1]) == (True, None)
    _, t = cm.swept_clear(q0, q1)
    assert ts[i] + (s - i) * (ts[i + 1] - ts[i]) == pytest.approx(t, abs=1e-3)


def test_a_mesh_object_is_as_far_as_the_same_box(tmp_path, ur5):
    """A cell mesh (an STL box, scaled) is loaded by coal and kept exact: its distance to
    the arm is the primitive box's."""
    import trimesh

    path = tmp_path / "block.stl"
    trimesh.creation.box(extents=(0.1, 0.2, 0.05)).export(path)
    pose = at(0.4, 0.2, 0.15)
    mesh = CellObject("block", Shape("mesh", mesh=path, scale=(2.0, 2.0, 2.0)), pose)
    box = CellObject("block", Shape("box", size=(0.2, 0.4, 0.1)), pose)
    q = ur5.home + np.array([10, 20, -15, 5, 0, 0]) * DEG
    d_mesh = CollisionModel.build(ur5, CellSpec(objects=(mesh,))).distances(q).per_pair
    d_box = CollisionModel.build(ur5, CellSpec(objects=(box,))).distances(q).per_pair
    for link in ("forearm_link", "wrist_1_link", "wrist_2_link"):
        assert d_mesh[(link, "block")] == pytest.approx(d_box[(link, "block")], abs=1e-6)


def test_the_speed_bound_holds_between_random_configurations(ur5, table_cell):
    """The bound conservative advancement rests on: no pair's distance changes by more than
    its weights times |Δq| (UR5: one geometry per link, so pairs of names are pairs)."""
    rng = np.random.default_rng(3)
    weights = dict(zip(table_cell.pairs, table_cell.speed_weights, strict=True))
    for _ in range(40):
        q0 = ur5.home + rng.uniform(-1.5, 1.5, 6)
        q1 = q0 + rng.uniform(-0.3, 0.3, 6) * rng.integers(0, 2, 6)
        d0, d1 = table_cell.distances(q0).per_pair, table_cell.distances(q1).per_pair
        for pair, w in weights.items():
            if d0[pair] > 0 and d1[pair] > 0:  # signed depths inside are EPA's estimates
                # GJK's own tolerance (its answer depends on its warm start by ~1e-6 m)
                assert abs(d1[pair] - d0[pair]) <= w @ np.abs(q1 - q0) + 1e-5, pair


def test_a_tree_robots_held_branch_is_where_the_full_model_puts_it():
    """Baxter, reduced to one arm: the geometry of every link (the other arm's, held at its
    locked values, included) is placed as on the full model, and home is clear."""
    import pinocchio as pin

    from pendant.kinematics.catalog import package_search_path

    baxter = Robot.load(
        Path(str(metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")))
        / "example-robot-data/robots/baxter_description/urdf/baxter.urdf"
    )
    cm = CollisionModel.build(baxter)
    assert not cm.collides(baxter.home)
    ok, _ = cm.swept_clear(baxter.home, baxter.home)
    assert ok
    full = pin.buildModelFromUrdf(str(baxter.urdf_path))
    q = pin.neutral(full)
    values = {**baxter.locked_joints, **dict(zip(baxter.joint_names, baxter.home, strict=True))}
    for name, v in values.items():
        q[full.joints[full.getJointId(name)].idx_q] = v
    dirs = [str(p) for p in package_search_path(baxter.urdf_path)]
    full_geom = pin.buildGeomFromUrdf(full, str(baxter.urdf_path), pin.COLLISION, package_dirs=dirs)
    full_data = pin.GeometryData(full_geom)
    pin.updateGeometryPlacements(full, full.createData(), full_geom, full_data, q)
    geom = cm.geometry_model
    data = pin.GeometryData(geom)
    pin.updateGeometryPlacements(baxter.model, baxter.model.createData(), geom, data, baxter.home)
    where = {o.name: full_data.oMg[i] for i, o in enumerate(full_geom.geometryObjects)}
    checked = 0
    for i, o in enumerate(geom.geometryObjects):
        if o.name in where:
            assert np.allclose(data.oMg[i].homogeneous, where[o.name].homogeneous, atol=1e-12)
            checked += 1
    assert checked >= 30 and any(o.name.startswith("right_") for o in geom.geometryObjects)


def test_pairs_touching_at_home_are_not_checked(ur5):
    """A big tool ball around the flange touches wrist_1 at home: that pair is left out,
    while the ball against the table is still checked."""
    ball = ToolShape("tool0", Shape("sphere", radius=0.12), np.eye(4))
    cm = CollisionModel.build(ur5, CellSpec(objects=(TABLE,), tool=ball, allowed_pairs=ON_TABLE))
    assert cm.excluded[("wrist_1_link", TOOL)] == "touching at home"
    assert ("wrist_1_link", TOOL) not in cm.pairs and (TOOL, "table") in cm.pairs
    assert not cm.collides(ur5.home)


def test_queries_from_several_threads_agree_with_one(ur5, table_cell):
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(5)
    Q = [ur5.home + rng.uniform(-1, 1, 6) for _ in range(60)]
    alone = [table_cell.distances(q).distance for q in Q]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda q: table_cell.distances(q).distance, Q))
    assert together == pytest.approx(alone, abs=1e-5)
