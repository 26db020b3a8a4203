"""The robot in its cell as a collision model: the links' geometry from the URDF, the cell's
objects and the tool's shape, in one Pinocchio geometry model whose distances coal computes.

**Geometry.** Each link's ``<collision>`` geometry (its ``<visual>`` geometry where it has
none), built by Pinocchio on the robot's own model (the reduced one of a tree-shaped robot or
of locked joints: the links on held joints ride on their frames). Link meshes become their
convex hulls (coal's ``buildConvexHull``): a hull contains its mesh, so a distance is never
over-estimated and a collision never missed, and coal gives hulls and primitives a signed
distance (the penetration depth when negative, by EPA) in microseconds. Cell objects are coal
primitives (``Box``, ``Cylinder``, ``Sphere``); a cell mesh is kept exact (``BVHModelOBBRSS``
from coal's mesh loader). The tool's shape rides on its frame.

**Pairs.** Link-object and tool-object pairs (but for the links no joint moves: the base
stands where it is mounted, on the table or the floor), and link-link and tool-link pairs
except:
geometry on the same joint or on joints that are parent and child (adjacent links), pairs
that touch in the robot's home pose (distance <= :data:`CONTACT_TOLERANCE`), the
robot.toml's ``[collision] allowed`` pairs and the cell's
:attr:`~pendant.workcell.spec.CellSpec.allowed_pairs`.
Objects are never checked against each other (they do not move).

**Nothing slips between samples** (:meth:`CollisionModel.swept_clear`). Between two
configurations ``q0`` and ``q1`` the joints move on the straight line ``q(t) = q0 + t (q1 -
q0)``, t in [0, 1]. A point ``p`` of a link moves at ``|dp/dt| <= Σ_j |Δq_j| r_j``, where the
sum is over the joints that move the link, and ``r_j`` bounds the distance of ``p`` from the
axis of joint j (revolute; 1 for a prismatic joint): ``|∂p/∂q_j| = |ω_j × (p - o_j)| <=
|p - o_j|``. The bound ``r_j`` is computed once, for every configuration at once, by the
triangle inequality along the chain: the lengths of the joint placements from joint j to the
link's joint (plus the stroke of any prismatic joint among them), plus the distance from the
link's joint of the centre of each of its geometries' bounding spheres, plus their radius.
So ``|p(t) - p(s)| <= |t - s| Σ_j |Δq_j| r_j`` for every point: a safe over-approximation.
For a link-link pair only the joints that move one link and not the other count (the others
move both rigidly together). A pair at distance ``d`` at time s with bound rate ``B`` cannot
come within ``margin`` before ``s + (d - margin) / B``: conservative advancement steps each
pair to that time, evaluating only the pairs that are due, until t = 1 (clear) or a pair is
within ``margin + CONTACT_TOLERANCE`` (the first contact time, found from the left). Along a
polyline of samples (:meth:`CollisionModel.sweep`) each pair keeps its budget across the
samples: its distance when last computed, less the bound of the motion since, summed over
the intervals crossed; so the cost is set by how close the pairs come, not by the number of
samples. Between two samples the motion is taken as the chord in joint space (a PTP's own
path; for a LIN or CIRC the samples are one control period apart).

**Margin.** The cell's margin is for the pairs with a cell object (link-object,
tool-object: :attr:`Clearance.cell_distance`); the arm's own pairs are checked for contact
only (a link's hull is, by design, millimetres from its neighbours' hulls).

Thread safety like the :class:`~pendant.kinematics.Robot`: the model is immutable once built,
and every thread has its own Pinocchio and geometry data.
"""

from __future__ import annotations

import threading
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..kinematics import Robot
from ..kinematics.catalog import mesh_file_problem, package_search_path, resolve_package_uri
from ..kinematics.urdf import read_urdf
from .spec import CellSpec, Shape

__all__ = ["CollisionModel", "Clearance", "TOOL", "CONTACT_TOLERANCE"]

TOOL = "tool"
"""The name of the tool's shape in pairs and messages."""

CONTACT_TOLERANCE = 1e-5
"""[m] :meth:`CollisionModel.swept_clear` reports a contact within this much of the margin
(conservative advancement converges on a grazing contact only geometrically)."""


@dataclass(frozen=True)
class Clearance:
    """The smallest signed distance between the checked pairs in one configuration."""

    distance: float
    """[m] smallest signed distance over all pairs (negative: penetrating); +inf with no
    pairs."""
    pair: tuple[str, str] | None
    """The names (link, object, or ``tool``) of the closest pair, or None with no pairs."""
    cell_distance: float = float("inf")
    """[m] the smallest signed distance over the pairs with a cell object (link-object and
    tool-object: those the cell's margin is for); +inf with none."""
    cell_pair: tuple[str, str] | None = None
    """The names of the closest pair with a cell object (the object second), or None."""
    per_pair: dict[tuple[str, str], float] = field(default_factory=dict, repr=False)
    """[m] the smallest signed distance of every checked pair of names."""

    @property
    def penetration(self) -> float:
        """[m] how deep the closest pair penetrates (0 when clear)."""
        return max(0.0, -self.distance)

    @property
    def collides(self) -> bool:
        """Whether some pair touches or penetrates."""
        return self.distance <= 0.0


class _Scratch(threading.local):
    def __init__(self, model: pin.Model, geom: pin.GeometryModel):
        self.data = model.createData()
        self.geom = pin.GeometryData(geom)


class CollisionModel:
    """The robot's links, the tool's shape and the cell's objects, with the pairs checked.
    Build it with :meth:`build`; immutable; every method may be called from several threads.
    """

    def __init__(
        self,
        robot: Robot,
        geom: pin.GeometryModel,
        names: list[str],
        weights: np.ndarray,
        excluded: dict[tuple[str, str], str],
        n_robot: int,
        tool_index: int | None,
        skipped: list[str],
    ):
        self._robot = robot
        self._model = robot.model
        self._geom = geom
        self._names = names  # per geometry object: its link, object or TOOL
        self._pairs = [
            (names[p.first], names[p.second]) for p in geom.collisionPairs
        ]  # per pair index
        self._weights = weights  # (npairs, nv): the speed bound of each pair per |dq_j|
        self._weights.setflags(write=False)
        objects = {i for i in range(n_robot, geom.ngeoms) if i != tool_index}
        self._with_object = np.array(
            [p.first in objects or p.second in objects for p in geom.collisionPairs], bool
        )  # per pair: a link or the tool against a cell object (the margin's pairs)
        self._excluded = excluded
        self._skipped = tuple(skipped)
        self._scratch = _Scratch(self._model, geom)

    # ------------------------------------------------------------------ building
    @classmethod
    def build(cls, robot: Robot, cell: CellSpec | None = None) -> CollisionModel:
        """The collision model of `robot` in `cell` (None: the robot alone, self-collision).

        Raises:
            InvalidInputError: an object is named like a link or ``tool``, or the tool's frame
                is not a frame of the robot.
        """
        model = robot.model
        geom, skipped = _robot_geometry(robot)
        names = [model.frames[o.parentFrame].name for o in geom.geometryObjects]
        links = set(names)
        n_robot = geom.ngeoms
        cell = cell or CellSpec()
        for obj in cell.objects:
            if obj.name in links or obj.name == TOOL:
                raise InvalidInputError(
                    f"cell object {obj.name!r} has the name of a "
                    f"{'link' if obj.name in links else 'tool'} of {robot.name}; rename it",
                    argument="cell",
                )
            go = pin.GeometryObject(
                f"cell:{obj.name}",
                0,
                0,
                pin.SE3(np.asarray(obj.pose, float)),
                _coal_shape(obj.shape),
            )
            geom.addGeometryObject(go)
            names.append(obj.name)
        tool_index = None
        if cell.tool is not None:
            if not model.existFrame(cell.tool.frame):
                raise InvalidInputError(
                    f"the tool's frame {cell.tool.frame!r} is not a frame of {robot.name}",
                    argument="cell.tool.frame",
                )
            fid = model.getFrameId(cell.tool.frame)
            frame = model.frames[fid]
            placement = frame.placement * pin.SE3(np.asarray(cell.tool.pose, float))
            go = pin.GeometryObject(
                "tool", frame.parentJoint, fid, placement, _coal_shape(cell.tool.shape)
            )
            tool_index = geom.addGeometryObject(go)
            names.append(TOOL)
        moving_robot = list(range(n_robot)) + ([tool_index] if tool_index is not None else [])
        objects = [i for i in range(geom.ngeoms) if i >= n_robot and i != tool_index]
        allowed = {frozenset(p) for p in (*robot.collision_allowed, *cell.allowed_pairs)}
        excluded: dict[tuple[str, str], str] = {}
        candidates = []
        for a in moving_robot:
            for b in objects:
                if geom.geometryObjects[a].parentJoint == 0:
                    # no joint moves it: the base stands where it is mounted (on the table)
                    excluded.setdefault((names[a], names[b]), "fixed to the base")
                    continue
                candidates.append((a, b, False))
        for ia, a in enumerate(moving_robot):
            for b in moving_robot[ia + 1 :]:
                ja, jb = geom.geometryObjects[a].parentJoint, geom.geometryObjects[b].parentJoint
                if ja == jb or model.parents[ja] == jb or model.parents[jb] == ja:
                    key = (names[a], names[b])
                    if names[a] != names[b]:
                        excluded.setdefault(key, "adjacent")
                    continue
                candidates.append((a, b, True))
        self_pairs = []
        for a, b, is_self in candidates:
            key = (names[a], names[b])
            if frozenset(key) in allowed:
                excluded.setdefault(key, "allowed")
                continue
            geom.addCollisionPair(pin.CollisionPair(a, b))
            if is_self:
                self_pairs.append(len(geom.collisionPairs) - 1)
        # pairs touching at home are excluded (the arm's own design, not a collision)
        data, gdata = model.createData(), pin.GeometryData(geom)
        pin.updateGeometryPlacements(model, data, geom, gdata, robot.home)
        touching = []
        for k in self_pairs:
            r = pin.computeDistance(geom, gdata, k)
            if r.min_distance <= CONTACT_TOLERANCE:
                touching.append(k)
        for k in reversed(touching):
            p = geom.collisionPairs[k]
            excluded.setdefault((names[p.first], names[p.second]), "touching at home")
            geom.removeCollisionPair(p)
        weights = _speed_weights(model, geom)
        return cls(robot, geom, names, weights, excluded, n_robot, tool_index, skipped)

    # ------------------------------------------------------------------ what it holds
    @property
    def robot(self) -> Robot:
        return self._robot

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The checked pairs of names, one per pair of geometries (a link of several
        geometries appears more than once)."""
        return tuple(self._pairs)

    @property
    def links_without_geometry(self) -> tuple[str, ...]:
        """Links whose mesh files are missing or unreadable (so not checked), by name."""
        return self._skipped

    @property
    def speed_weights(self) -> np.ndarray:
        """(len(pairs), n): the bound on how fast each pair can approach, per unit |Δq_j|
        of each joint [m/rad or m/m] (the module's docstring). Read-only."""
        return self._weights

    @property
    def excluded(self) -> dict[tuple[str, str], str]:
        """Pairs of names not checked, and why ('adjacent', 'touching at home', 'allowed')."""
        return dict(self._excluded)

    @property
    def geometry_model(self) -> pin.GeometryModel:
        """The Pinocchio geometry model (shared: read it, never modify it)."""
        return self._geom

    # ------------------------------------------------------------------ queries
    def distances(self, q) -> Clearance:
        """The smallest signed distance [m] over all checked pairs at `q`, which pair, and
        the smallest distance of every pair of names."""
        q = self._robot.check_q(q)
        s = self._scratch
        pin.computeDistances(self._model, s.data, self._geom, s.geom, q)
        per_pair: dict[tuple[str, str], float] = {}
        inf = float("inf")
        best, best_pair, cell, cell_pair = inf, None, inf, None
        for key, r, with_object in zip(
            self._pairs, s.geom.distanceResults, self._with_object, strict=True
        ):
            d = r.min_distance
            if d < per_pair.get(key, inf):
                per_pair[key] = d
            if d < best:
                best, best_pair = d, key
            if with_object and d < cell:
                cell, cell_pair = d, key
        return Clearance(float(best), best_pair, float(cell), cell_pair, per_pair)

    def collides(self, q) -> bool:
        """Whether some checked pair touches or penetrates at `q` (stops at the first)."""
        q = self._robot.check_q(q)
        s = self._scratch
        return bool(pin.computeCollisions(self._model, s.data, self._geom, s.geom, q, True))

    def swept_clear(self, q0, q1, margin: float = 0.0) -> tuple[bool, float | None]:
        """Whether the straight joint motion from `q0` to `q1` keeps the arm and the tool
        farther than `margin` [m] from every cell object, and the arm's own pairs apart:
        ``(True, None)``, or ``(False, t)`` with ``t`` in [0, 1] the first time a pair comes
        within its margin (to :data:`CONTACT_TOLERANCE`; `margin` for the pairs with an
        object, 0 for the arm's own). By conservative advancement (the module's docstring):
        nothing slips between samples."""
        q0 = self._robot.check_q(q0, "q0")
        q1 = self._robot.check_q(q1, "q1")
        return self.sweep(np.array([q0, q1]), margin)

    def sweep(self, Q, margin: float = 0.0) -> tuple[bool, float | None]:
        """:meth:`swept_clear` along the polyline through the samples `Q` (m, n) [rad or m]:
        ``(True, None)``, or ``(False, s)`` with ``s`` the first contact as a fractional
        sample index (``i + t``: t of the way from ``Q[i]`` to ``Q[i + 1]``).

        Each pair keeps its budget across samples (the distance it had when last computed,
        less the bound of the motion since), so a pair far from contact is computed once for
        a whole trajectory, however many samples it has."""
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self._robot.dof or len(Q) == 0:
            raise InvalidInputError(
                f"Q must be (m, {self._robot.dof}) joint values, got shape {Q.shape}",
                argument="Q",
            )
        for i in (0, len(Q) - 1):
            self._robot.check_q(Q[i], "Q")
        if not np.all(np.isfinite(Q)):
            raise InvalidInputError("Q must be finite", argument="Q")
        npairs = len(self._pairs)
        if npairs == 0:
            return True, None
        # cum[k, i]: the bound on how far pair k can have approached from Q[0] to Q[i] [m]
        steps = np.abs(np.diff(Q, axis=0))
        cum = np.zeros((npairs, len(Q)))
        np.cumsum(self._weights @ steps.T, axis=1, out=cum[:, 1:])
        margins = np.where(self._with_object, float(margin), 0.0)
        s = self._scratch
        model, geom, gdata = self._model, self._geom, s.geom
        last = len(Q) - 1
        if last == 0:
            Q = np.vstack([Q, Q])  # one sample: a motion that stays there
            cum = np.hstack([cum, cum])
            last = 1
        due_at = np.zeros(npairs)  # fractional sample index where each pair is due
        update, distance = pin.updateGeometryPlacements, pin.computeDistance
        data = s.data
        pos = 0.0
        update(model, data, geom, gdata, Q[0])
        pin.computeDistances(geom, gdata)  # every pair is due at the start: one call in C++
        due = range(npairs)
        dist = [r.min_distance for r in gdata.distanceResults]
        while True:
            i = min(int(pos), last - 1)
            t = pos - i
            for k, d in zip(due, dist, strict=True):
                gap = d - margins[k]
                if gap <= CONTACT_TOLERANCE:
                    return False, pos
                row = cum[k]
                target = row[i] + t * (row[i + 1] - row[i]) + gap
                j = int(row.searchsorted(target))
                if j > last:
                    due_at[k] = np.inf
                else:  # row[j - 1] < target <= row[j]
                    due_at[k] = j - 1 + (target - row[j - 1]) / (row[j] - row[j - 1])
            pos = float(due_at.min())
            if pos > last:
                return True, None
            i = min(int(pos), last - 1)
            update(model, data, geom, gdata, Q[i] + (pos - i) * (Q[i + 1] - Q[i]))
            due = (due_at <= pos).nonzero()[0]
            dist = [distance(geom, gdata, int(k)).min_distance for k in due]


# ---------------------------------------------------------------------- building blocks
def _robot_geometry(robot: Robot) -> tuple[pin.GeometryModel, list[str]]:
    """The links' geometry on the robot's model, meshes as convex hulls; and the links whose
    mesh files could not be used (skipped)."""
    if robot.urdf_path is None:
        return pin.GeometryModel(), []
    info = read_urdf(robot.urdf_path)
    root = ET.fromstring(info.xml)
    skipped = []
    for link in root.findall("link"):
        if link.find("collision") is None:
            for vis in link.findall("visual"):
                el = ET.SubElement(link, "collision")
                el.extend(list(vis))
                mat = el.find("material")
                if mat is not None:
                    el.remove(mat)
        for col in link.findall("collision"):
            mesh = col.find("geometry/mesh")
            if mesh is None:
                continue
            path = resolve_package_uri(mesh.get("filename", ""), robot.urdf_path)
            if mesh_file_problem(path) is not None:
                link.remove(col)
                skipped.append(link.get("name", "?"))
            else:
                mesh.set("filename", str(path.resolve()))
        for vis in link.findall("visual"):
            link.remove(vis)
    dirs = [str(p) for p in package_search_path(robot.urdf_path)]
    geom = pin.buildGeomFromUrdfString(
        robot.model, ET.tostring(root, encoding="unicode"), pin.COLLISION, None, dirs
    )
    for o in geom.geometryObjects:
        g = o.geometry
        if isinstance(g, coal.BVHModelBase) and g.num_vertices >= 4:
            try:
                g.buildConvexHull(True, "Qt")
            except Exception:  # noqa: BLE001  (a degenerate mesh: keep it exact)
                continue
            if g.convex is not None:
                o.geometry = g.convex
    return geom, sorted(set(skipped))


def _coal_shape(shape: Shape) -> coal.CollisionGeometry:
    """A coal geometry for a cell shape (SI)."""
    if shape.kind == "box":
        return coal.Box(*map(float, shape.size))
    if shape.kind == "cylinder":
        return coal.Cylinder(float(shape.radius), float(shape.length))
    if shape.kind == "sphere":
        return coal.Sphere(float(shape.radius))
    if shape.kind == "mesh":
        loader = coal.MeshLoader()
        return loader.load(str(shape.mesh), np.asarray(shape.scale, float))
    raise InvalidInputError(f"unknown shape kind {shape.kind!r}", argument="shape.kind")


def _bounding_sphere(g: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Centre (in the geometry's frame) and radius [m] of a sphere holding the geometry."""
    g.computeLocalAABB()
    return np.array(g.aabb_center, float), float(g.aabb_radius)


def _stroke(model: pin.Model, j: int) -> float:
    """[m] how far prismatic joint `j` can move its child from its placement (0: revolute)."""
    jm = model.joints[j]
    if not jm.shortname().startswith("JointModelP"):
        return 0.0
    lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
    return float(max(abs(lo), abs(hi)))


def _reach(model: pin.Model, o: pin.GeometryObject, upto: int) -> float:
    """[m] a bound, for every configuration, on the distance of any point of `o` from the
    origin of joint `upto` (an ancestor of its joint, or 0: the world's origin)."""
    c, radius = _bounding_sphere(o.geometry)
    reach = float(np.linalg.norm(o.placement.act(c))) + radius  # from its own joint's origin
    j = o.parentJoint
    while j != upto and j > 0:
        reach += float(np.linalg.norm(model.jointPlacements[j].translation)) + _stroke(model, j)
        j = model.parents[j]
    return reach


def _chain_length(model: pin.Model, j: int, upto: int) -> float:
    """[m] a bound on the distance between the origins of joint `j` and of its ancestor
    `upto` (0: the world's origin), for every configuration."""
    length = 0.0
    while j != upto and j > 0:
        length += float(np.linalg.norm(model.jointPlacements[j].translation)) + _stroke(model, j)
        j = model.parents[j]
    return length


def _speed_weights(model: pin.Model, geom: pin.GeometryModel) -> np.ndarray:
    """(npairs, nv): for each pair, the bound on how fast its two geometries approach each
    other per unit |Δq_j| of each joint (the module's docstring): for a joint moving one of
    them and not the other, 1 (prismatic) or the smaller of the two geometries' distances
    from its axis (revolute: turning A about the axis moves it against B as turning B back
    about the same axis would)."""
    objects = geom.geometryObjects
    supports = [[j for j in model.supports[o.parentJoint] if j > 0] for o in objects]
    weights = np.zeros((len(geom.collisionPairs), model.nv))
    for k, p in enumerate(geom.collisionPairs):
        a, b = p.first, p.second
        common = set(supports[a]) & set(supports[b])
        c = max(common) if common else 0
        for mover, other in ((a, b), (b, a)):
            for j in supports[mover]:
                if j in common:
                    continue  # moves both rigidly together
                v = model.joints[j].idx_v
                if _stroke(model, j) or model.joints[j].shortname().startswith("JointModelP"):
                    weights[k, v] += 1.0
                    continue
                own = _reach(model, objects[mover], j)
                theirs = _reach(model, objects[other], c) + _chain_length(model, j, c)
                weights[k, v] += min(own, theirs)
    return weights
