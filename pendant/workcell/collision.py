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
Tighter where it can be shown: the speed of a point about a revolute axis is its distance
from the axis, so for a geometry on the joint itself (rigid in its frame) ``r_j`` is the
largest distance of its hull's vertices from the axis, and for one on a revolute child of
it the largest over every turn of the child (each vertex on a circle: a closed-form bound);
for a fixed geometry (an object) and an axis fixed in the cell, the same of its vertices.
A joint whose axis is fixed in the cell and parallel to an axis of a fixed box, turning a
geometry that stays (in every configuration, by the bound above) over the box's face across
the axis, does not change their distance (the closest point of the box is straight along
the axis from every point of the geometry): its weight for the pair is 0 (a robot turning on
its table). Such a pair's distance is then a function of the child joint's angle alone (the
lowest vertex's height): a table of lower bounds per :data:`_SLAB_CELLS`-th of a turn lets
the sweep leave it unfollowed over a motion whose angles keep it above the margin and the
smallest distance so far (it can then neither touch nor lower the smallest clearance).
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

**What it costs** (:meth:`CollisionModel.sweep_clearance`). Every pair is computed at both
ends of the motion, in one call to C++ each (a sweep starting where the thread's last one
ended reuses the distances there). A distance ``d`` computed at bound-length ``c`` holds
both ways: the pair stays farther than its margin from ``c - (d - margin)`` to
``c + (d - margin)``. So a pair whose two end distances cover the motion's bound between
them is clear without more (most pairs, most motions); the others are followed one by one
from the start, nearest first: from the front ``f`` (all before it clear) a distance is
tried a step ``a`` beyond it, the step chosen so that, if the gap goes on closing as fast as
it was seen to, the distance there holds back to ``f`` (then one computation advances by
``a`` and its own gap); when it does not, the front itself is computed, as plain
conservative advancement does. The first contact is only ever declared at a front, so it is
the first. The cost is set by how close pairs come and how loose their bound is, not by the
number of samples.

**The smallest clearance** is sought the same way: each pair with an object steps towards
``max(margin, best - tolerance)`` instead of the margin, ``best`` the smallest such distance
computed so far (a program's motions pass it on), which only falls; the certificates given
with a higher threshold stay valid. When the sweep ends clear, every pair with an object
stayed at least ``best - tolerance`` away, and ``best`` was computed at a configuration of the
motion: the true smallest clearance is within the tolerance below it.

**Kept models** (:meth:`CollisionModel.for_cell`): a model is kept per robot object and cell
content (the last :data:`MODEL_CACHE_SIZE`), and the robot's link geometry (its meshes
loaded, their hulls made) per robot model, so that planning again (the web pendant, on every
edit) does not build it again; a change of the cell file, or of a mesh file it names, builds
a new one.

**Margin.** The cell's margin is for the pairs with a cell object (link-object,
tool-object: :attr:`Clearance.cell_distance`); the arm's own pairs are checked for contact
only (a link's hull is, by design, millimetres from its neighbours' hulls).

Thread safety like the :class:`~pendant.kinematics.Robot`: the model is immutable once built,
and every thread has its own Pinocchio and geometry data.
"""

from __future__ import annotations

import importlib
import os
import threading
import xml.etree.ElementTree as ET
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInputError
from ..kinematics import Robot
from ..kinematics.catalog import mesh_file_problem, package_search_path, resolve_package_uri
from ..kinematics.urdf import read_urdf
from .spec import CellSpec, Shape


class _OnFirstUse:
    """Pinocchio and coal, imported when a collision model is first built (not when the
    planner imports this module: a check without a cell never needs them, and they are
    60-80 ms of its start-up); the real module then takes this one's place."""

    def __init__(self, module: str, alias: str):
        self._module, self._alias = module, alias

    def __getattr__(self, name: str):
        module = importlib.import_module(self._module)
        globals()[self._alias] = module
        return getattr(module, name)


coal = _OnFirstUse("coal", "coal")
pin = _OnFirstUse("pinocchio", "pin")

__all__ = [
    "CollisionModel",
    "Clearance",
    "Sweep",
    "TOOL",
    "CONTACT_TOLERANCE",
    "CLEARANCE_TOLERANCE",
    "MODEL_CACHE_SIZE",
]

TOOL = "tool"
"""The name of the tool's shape in pairs and messages."""

CONTACT_TOLERANCE = 1e-5
"""[m] :meth:`CollisionModel.swept_clear` reports a contact within this much of the margin
(conservative advancement converges on a grazing contact only geometrically)."""

CLEARANCE_TOLERANCE = 1e-3
"""[m] :meth:`CollisionModel.sweep_clearance` finds the smallest clearance of a motion
within this much (the true smallest is at most this much below the one reported)."""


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


@dataclass(frozen=True)
class Sweep:
    """What :meth:`CollisionModel.sweep_clearance` found along a motion."""

    clear: bool
    """Whether no pair came within its margin."""
    contact: float | None
    """The first time a pair came within its margin, as a fractional sample index, or None
    when clear."""
    closest: float
    """[m] the smallest distance between the arm or the tool and a cell object computed
    (+inf with no such pairs). When clear, and sought with a tolerance: the motion's
    smallest clearance within it (:meth:`CollisionModel.sweep_clearance`)."""
    closest_pair: tuple[str, str] | None
    """The names of that pair (the object second), or None."""
    closest_at: float | None
    """Where it was computed, as a fractional sample index, or None."""


_SAME_Q = 1e-9
"""[rad or m] A sweep starting this close to where the last one ended reuses its distances
(less the bound of the motion between: still a lower bound)."""


class _Scratch(threading.local):
    def __init__(self, model: pin.Model, geom: pin.GeometryModel):
        self.data = model.createData()
        self.geom = pin.GeometryData(geom)
        self.results = list(self.geom.distanceResults)
        """The distance results of the pairs, one Python object each, bound once (they see
        every computation: references into the vector, which never changes size)."""
        self.last: tuple[np.ndarray, np.ndarray] | None = None
        """The configuration where the thread's last sweep ended, and every pair's distance
        there (a program's next motion starts there)."""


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
        *,
        slabs: dict[int, tuple[int, np.ndarray]] | None = None,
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
        # per pair index: (the joint's index in q, its lower bounds per cell of a turn)
        # (_slab_table)
        self._slabs = dict(slabs or {})

    # ------------------------------------------------------------------ building
    @classmethod
    def for_cell(cls, robot: Robot, cell: CellSpec | None = None) -> CollisionModel:
        """:meth:`build`, kept: the model of the same `robot` (the same object) in a cell of
        the same content (objects, shapes, poses, tool, allowed pairs; a mesh object's file
        by its path, size and modification time) is built once and then reused, the last
        :data:`MODEL_CACHE_SIZE` of them (a plan is made again on every edit in the web
        pendant; the cell file is read again each time, a change of it builds a new model).
        Safe from several threads (two may build the same model at once; one is kept).

        Raises:
            InvalidInputError: as :meth:`build`.
        """
        key = (id(robot), _cell_key(cell))
        with _CACHE_LOCK:
            model = _CACHE.get(key)
            if model is not None and model.robot is robot:
                _CACHE.move_to_end(key)
                _CACHE_COUNTS["hits"] += 1
                return model
            _CACHE_COUNTS["misses"] += 1
        model = cls.build(robot, cell)  # outside the lock: it takes tens of milliseconds
        with _CACHE_LOCK:
            model = _CACHE.setdefault(key, model)  # the model holds `robot`: id stays its
            _CACHE.move_to_end(key)
            while len(_CACHE) > MODEL_CACHE_SIZE:
                _CACHE.popitem(last=False)
        return model

    @staticmethod
    def cache_clear() -> None:
        """Forget the models :meth:`for_cell` keeps, and the robots' geometry: the next
        build is as in a fresh process."""
        with _CACHE_LOCK:
            _CACHE.clear()
            _ROBOT_GEOMETRY.clear()

    @staticmethod
    def cache_info() -> dict[str, int]:
        """How often :meth:`for_cell` reused a model (``hits``) and built one (``misses``),
        and how many it keeps (``size``)."""
        with _CACHE_LOCK:
            return {**_CACHE_COUNTS, "size": len(_CACHE)}

    @classmethod
    def build(cls, robot: Robot, cell: CellSpec | None = None) -> CollisionModel:
        """The collision model of `robot` in `cell` (None: the robot alone, self-collision).

        Raises:
            InvalidInputError: an object is named like a link or ``tool``, or the tool's frame
                is not a frame of the robot.
        """
        model = robot.model
        geom, skipped = _robot_geometry_of(robot)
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
        known = set(names)
        for pair in cell.allowed_pairs:
            for name in pair:
                if name not in known:
                    links = ", ".join(dict.fromkeys(names[:n_robot]))
                    raise InvalidInputError(
                        f"the cell allows the pair {list(pair)}, but {name!r} is neither a "
                        f"link of {robot.name} with geometry ({links}), the tool, nor an object "
                        "of the cell",
                        argument="cell.allowed",
                    )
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
        weights, slabs = _speed_weights(model, geom)
        return cls(robot, geom, names, weights, excluded, n_robot, tool_index, skipped, slabs=slabs)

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
    def slab_bounded(self) -> tuple[int, ...]:
        """The pairs (indices into :attr:`pairs`) whose distance is a function of one joint's
        angle, bounded below per cell of a turn (a link on a child of a fixed vertical axis
        over a table; :meth:`slab_bound`)."""
        return tuple(sorted(self._slabs))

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

    def closest_of(self, q, pairs) -> tuple[float, tuple[str, str] | None]:
        """The smallest signed distance [m] at `q` over the checked pairs of indices `pairs`
        (into :attr:`pairs`), and its pair of names; ``(inf, None)`` with none. Only those
        pairs are computed (a few where :meth:`distances` computes them all), each from
        coal's default guess: the same at `q` whatever the thread computed before (the
        sweep's distances start from the last one's, and differ from these by up to a few
        micrometres)."""
        q = self._robot.check_q(q)
        s = self._scratch
        pin.updateGeometryPlacements(self._model, s.data, self._geom, s.geom, q)
        objects, placements = self._geom.geometryObjects, s.geom.oMg
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        best, best_k = float("inf"), None
        for k in pairs:
            p = self._geom.collisionPairs[int(k)]
            result.clear()
            d = coal.distance(
                objects[p.first].geometry,
                _transform(placements[p.first]),
                objects[p.second].geometry,
                _transform(placements[p.second]),
                request,
                result,
            )
            if d < best:
                best, best_k = float(d), int(k)
        return best, None if best_k is None else self._pairs[best_k]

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
        r = self.sweep_clearance(Q, margin, tolerance=None)
        return (True, None) if r.clear else (False, r.contact)

    def sweep_clearance(
        self,
        Q,
        margin: float = 0.0,
        *,
        tolerance: float | None = CLEARANCE_TOLERANCE,
        known: float = float("inf"),
    ) -> Sweep:
        """:meth:`sweep`, and the smallest distance between the arm or tool and a cell
        object along the polyline, exact within `tolerance` [m] (None: not sought; the
        smallest distance the sweep happened to compute is still given).

        The smallest clearance is sought by the same conservative advancement, each pair
        with an object stepping towards ``max(margin, best - tolerance)`` instead of
        `margin`, ``best`` being the smallest distance computed so far (starting at
        `known`, the smallest of the motions before, for a whole program: those pairs then
        need only be followed down to it). So, up to the first contact (or the whole
        polyline when clear), every pair with an object stays at least
        ``min(known, closest) - tolerance`` away, and ``closest`` is a distance computed at
        a configuration of the motion: the true smallest clearance is within `tolerance`
        below ``min(known, closest)`` (when that is above `margin`)."""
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
        if tolerance is not None and not tolerance > 10 * CONTACT_TOLERANCE:
            raise InvalidInputError(
                f"tolerance must be more than {10 * CONTACT_TOLERANCE} m, got {tolerance}",
                argument="tolerance",
            )
        inf = float("inf")
        npairs = len(self._pairs)
        if npairs == 0:
            return Sweep(True, None, inf, None, None)
        if len(Q) == 1:
            Q = np.vstack([Q, Q])  # one sample: a motion that stays there
        dQ = Q[1:] - Q[:-1]
        steps = np.abs(dQ)
        s = self._scratch
        model, geom, gdata, data = self._model, self._geom, s.geom, s.data
        update, distance = pin.updateGeometryPlacements, pin.computeDistance

        def every_pair(q: np.ndarray) -> np.ndarray:
            """Every pair's distance at `q`, in one call in C++; or, where the thread's last
            sweep ended (a program's motions follow one another, to rounding), the
            distances there less the bound of the motion from there to `q`."""
            if s.last is not None:
                q_last, d_last = s.last
                step = np.abs(q - q_last)
                if step.max() <= _SAME_Q:
                    return d_last - self._weights @ step
            update(model, data, geom, gdata, q)
            pin.computeDistances(geom, gdata)
            d = np.array([r.min_distance for r in s.results])
            s.last = (q.copy(), d)
            return d

        d0 = every_pair(Q[0])
        d1 = every_pair(Q[-1])
        with_object = self._with_object
        margin = float(margin)
        best, best_pair, best_at = inf, None, None
        if with_object.any():
            for d, at in ((d1, float(len(Q) - 1)), (d0, 0.0)):
                k = int(np.where(with_object, d, inf).argmin())
                if d[k] <= best:
                    best, best_pair, best_at = float(d[k]), k, at
        # the pairs with an object step towards max(margin, floor - delta); without a
        # tolerance, towards the margin alone (floor -inf)
        delta = 0.0 if tolerance is None else float(tolerance)
        floor = -inf if tolerance is None else min(best, float(known))
        thresholds = np.where(with_object, max(margin, floor - delta), 0.0)
        # total[k]: the bound on how far pair k can approach over the whole motion [m]
        total = self._weights @ steps.sum(axis=0)
        gap0, gap1 = d0 - thresholds, d1 - thresholds
        contact = 0.0 if (gap0 <= CONTACT_TOLERANCE).any() else inf
        # a pair is clear when the bound of the motion cannot close its gap at the start,
        # or its gaps at the two ends together (each end's distance holds around it, the
        # bound of the motion since or until subtracted); thresholds only fall, as `floor`
        # does, so what is clear stays clear
        open_ = (gap0 > CONTACT_TOLERANCE) & (gap0 <= total)
        open_ &= (gap1 <= CONTACT_TOLERANCE) | (gap0 + gap1 < total)
        last = len(Q) - 1
        followed = np.flatnonzero(open_)
        # cum[r, i]: the bound on how far the r-th pair followed can have approached from
        # Q[0] to Q[i] [m]
        cum = np.zeros((len(followed), len(Q)))
        np.cumsum(self._weights[followed] @ steps.T, axis=1, out=cum[:, 1:])
        for r in np.argsort(gap0[followed]).tolist():
            # nearest first: the smallest clearance is found early
            k = int(followed[r])
            objective = bool(with_object[k])
            if k in self._slabs:
                # a pair whose distance is a function of one joint's angle, bounded below per
                # cell of a turn: when that bound over the angles of the motion is above
                # both the margin and the smallest distance so far (with room for GJK's
                # tolerance), the pair is clear and can lower neither: nothing to follow
                need = max(margin, floor) if objective else 0.0
                if self.slab_bound(k, Q) >= need + _SLAB_ROOM:
                    continue
            row = cum[r]
            end, d_end = float(total[k]), float(d1[k])
            c, d, pos = 0.0, float(d0[k]), 0.0  # the last distance kept: [0, c + gap] clear
            closing = 0.0  # how fast the gap was seen to close, per unit of the bound
            missed = False  # whether the last step beyond the front fell short
            while True:
                if objective and d < best:
                    best, best_pair, best_at = d, k, pos
                    floor = min(floor, d)
                threshold = max(margin, floor - delta) if objective else 0.0
                gap = d - threshold
                if gap <= CONTACT_TOLERANCE:
                    contact = min(contact, pos)
                    break
                front = c + gap  # conservative advancement: the pair cannot close `gap` before
                end_gap = d_end - threshold
                if end_gap > CONTACT_TOLERANCE and front + end_gap >= end:
                    break  # clear up to where the end's distance holds
                if front > end:  # past the end (only by rounding if the end is within)
                    if end_gap <= CONTACT_TOLERANCE:
                        contact = min(contact, float(last))
                    break
                # try a step beyond the front, whose distance, if the gap goes on closing as
                # fast, holds back to the front: one computation where two would be
                ahead = 0.0 if missed else 0.9 * gap * (1.0 - closing) / (1.0 + closing)
                if ahead < 0.25 * gap or front + ahead >= end - max(end_gap, 0.0):
                    ahead = 0.0
                x = front + ahead
                j = int(row.searchsorted(x))  # row[j - 1] < x <= row[j]
                lo = float(row[j - 1])
                t = (x - lo) / (float(row[j]) - lo)
                if j - 1 + t >= contact:
                    if not ahead:
                        break  # after a contact found already: it does not matter
                    missed = True  # the front itself may come before it
                    continue
                update(model, data, geom, gdata, Q[j - 1] + t * dQ[j - 1])
                d_x = distance(geom, gdata, k).min_distance
                if ahead:
                    if objective and d_x < best:  # a distance of the motion all the same
                        best, best_pair, best_at = d_x, k, j - 1 + t
                        floor = min(floor, d_x)
                    gap_x = d_x - (max(margin, floor - delta) if objective else 0.0)
                    if gap_x <= CONTACT_TOLERANCE or gap_x < ahead:
                        missed = True  # it does not hold back to the front: step to it
                        continue
                closing = min(0.9, max(0.0, (d - d_x) / (gap + ahead)))
                c, d, pos, missed = x, d_x, j - 1 + t, False
        pair = None if best_pair is None else self._pairs[best_pair]
        if contact < inf:
            return Sweep(False, float(contact), best, pair, best_at)
        return Sweep(True, None, best, pair, best_at)

    def slab_bound(self, k: int, Q) -> float:
        """[m] A lower bound on the distance of pair `k` (one of :attr:`slab_bounded`) along
        the polyline `Q` (m, n), from its slab table: the least bound of the cells of the
        angles its joint passes (the range of its samples: each interval is a straight line
        in joint space; a cell more on each side for the rounding of the cell's index)."""
        i, lb = self._slabs[k]
        angles = np.asarray(Q, float)[:, i]
        lo, hi = float(angles.min()), float(angles.max())
        n = len(lb)
        width = 2 * np.pi / n
        if hi - lo >= 2 * np.pi - 3 * width:
            return float(lb.min())
        g0 = int(np.floor(lo / width)) % n - 1  # the cell before
        g1 = g0 + int(np.floor((hi - lo) / width)) + 4  # to a cell past the last
        return float(lb[np.arange(g0, g1) % n].min())  # cells wrapped around a turn


_SLAB_ROOM = 2e-5
"""[m] How far a slab table's bound must be above what it is compared with: GJK's distances
differ from the true ones by up to a few micrometres."""

MODEL_CACHE_SIZE = 8
"""How many collision models :meth:`CollisionModel.for_cell` keeps."""
_CACHE: OrderedDict[tuple, CollisionModel] = OrderedDict()
_CACHE_LOCK = threading.Lock()
_CACHE_COUNTS = {"hits": 0, "misses": 0}


def _shape_key(shape: Shape) -> tuple:
    stamp = None
    if shape.mesh is not None:
        try:
            st = os.stat(shape.mesh)
            stamp = (st.st_size, st.st_mtime_ns)
        except OSError:
            stamp = "unreadable"
    size = None if shape.size is None else tuple(map(float, shape.size))
    return (
        shape.kind,
        size,
        shape.radius,
        shape.length,
        None if shape.mesh is None else str(shape.mesh),
        stamp,
        tuple(map(float, shape.scale)),
    )


def _cell_key(cell: CellSpec | None) -> tuple | None:
    """What a collision model is made of in `cell` (not its margin: the sweep's argument)."""
    if cell is None:
        return None
    objects = tuple(
        (o.name, _shape_key(o.shape), np.asarray(o.pose, float).tobytes()) for o in cell.objects
    )
    tool = cell.tool
    tool_key = (
        None
        if tool is None
        else (tool.frame, _shape_key(tool.shape), np.asarray(tool.pose, float).tobytes())
    )
    return objects, tool_key, tuple(map(tuple, cell.allowed_pairs))


_ROBOT_GEOMETRY: OrderedDict[int, tuple[pin.Model, pin.GeometryModel, list[str]]] = OrderedDict()


def _robot_geometry_of(robot: Robot) -> tuple[pin.GeometryModel, list[str]]:
    """:func:`_robot_geometry`, the meshes loaded and their hulls made once per robot model
    (shared by the robot's tool views; a new cell of the same robot then builds in a few
    milliseconds): a copy, which shares the (immutable) coal geometries."""
    key = id(robot.model)
    with _CACHE_LOCK:
        kept = _ROBOT_GEOMETRY.get(key)
    if kept is None or kept[0] is not robot.model:
        geom, skipped = _robot_geometry(robot)
        kept = (robot.model, geom, skipped)  # holds the model: its id stays its own
        with _CACHE_LOCK:
            _ROBOT_GEOMETRY[key] = kept
            while len(_ROBOT_GEOMETRY) > MODEL_CACHE_SIZE:
                _ROBOT_GEOMETRY.popitem(last=False)
    return kept[1].copy(), list(kept[2])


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
    replaced = []  # (geometry element, its mesh, the placeholder put in its place)
    # binary STL meshes: their hulls made here from the vertices, a placeholder for
    # Pinocchio to place (it would load the mesh and build a BVH of it only to be replaced)
    hulls = {}
    for link in root.findall("link"):
        for i, col in enumerate(link.findall("collision")):
            shape = col.find("geometry")
            mesh = None if shape is None else shape.find("mesh")
            if mesh is None or not mesh.get("filename", "").lower().endswith(".stl"):
                continue
            hull = _stl_hull(mesh.get("filename", ""), mesh.get("scale"))
            if hull is not None:
                name = f"{link.get('name')}_{i}"  # as Pinocchio names it
                hulls[name] = (hull, mesh.get("filename"))
                shape.remove(mesh)
                replaced.append((shape, mesh, ET.SubElement(shape, "sphere", radius="0.01")))
    geom = None
    if hulls:
        geom = pin.buildGeomFromUrdfString(
            robot.model, ET.tostring(root, encoding="unicode"), pin.COLLISION, None, dirs
        )
        named = {o.name: o for o in geom.geometryObjects}
        if all(name in named for name in hulls):
            for name, (hull, filename) in hulls.items():
                named[name].geometry = hull
                named[name].meshPath = filename
        else:
            geom = None  # not named as expected: every mesh loaded by Pinocchio
    if geom is None:
        for shape, mesh, placeholder in replaced:  # the meshes back, for Pinocchio to load
            shape.remove(placeholder)
            shape.append(mesh)
        plain = ET.tostring(root, encoding="unicode")
        geom = pin.buildGeomFromUrdfString(robot.model, plain, pin.COLLISION, None, dirs)
    for o in geom.geometryObjects:
        g = o.geometry
        if isinstance(g, coal.BVHModelBase) and g.num_vertices >= 4:
            try:
                g.buildConvexHull(True, "Qt")
            except Exception:  # noqa: BLE001  (a degenerate mesh: keep it exact)
                continue
            if g.convex is not None:
                o.geometry = g.convex
    for o in geom.geometryObjects:
        o.geometry.computeLocalAABB()  # now: the geometry is shared once kept
    return geom, sorted(set(skipped))


_STL_TRIANGLE = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


def _stl_hull(filename: str, scale: str | None) -> coal.ConvexBase | None:
    """The convex hull (coal's, as ``buildConvexHull`` makes it) of the vertices of the binary
    STL file `filename`, scaled by the URDF's `scale` ("sx sy sz"); None when it is not
    a binary STL, or its hull cannot be made (Pinocchio's loader then reads it)."""
    try:
        factor = np.ones(3) if scale is None else np.array(scale.split(), float)
        factor = np.broadcast_to(factor, (3,))
        with open(filename, "rb") as f:
            data = f.read()
    except (OSError, ValueError):
        return None
    n = int.from_bytes(data[80:84], "little") if len(data) >= 84 else 0
    if n == 0 or len(data) != 84 + _STL_TRIANGLE.itemsize * n:
        return None  # an ASCII STL, or not an STL at all
    triangles = np.frombuffer(data, _STL_TRIANGLE, count=n, offset=84)
    corners = np.ascontiguousarray(triangles["vertices"].reshape(-1, 3))
    # each vertex once (a triangle's corners are stored with it): unique as 12-byte strings
    first = np.unique(corners.view(np.dtype((np.void, 12))).ravel(), return_index=True)[1]
    points = corners[np.sort(first)].astype(float) * factor
    if len(points) < 4 or not np.all(np.isfinite(points)):
        return None
    vertices = coal.StdVec_Vec3s()
    vertices.extend(list(points))
    try:
        return coal.Convex.convexHull(vertices, True, "Qt")
    except Exception:  # noqa: BLE001  (degenerate: flat, or all on a line)
        return None


def _transform(M: pin.SE3) -> coal.Transform3s:
    return coal.Transform3s(M.rotation, M.translation)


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
    if not g.aabb_radius > 0:  # not computed yet (a robot's kept geometry has it: not again)
        g.computeLocalAABB()
    return np.array(g.aabb_center, float), float(g.aabb_radius)


def _stroke(model: pin.Model, j: int) -> float:
    """[m] how far prismatic joint `j` can move its child from its placement (0: revolute)."""
    jm = model.joints[j]
    if not jm.shortname().startswith("JointModelP"):
        return 0.0
    lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
    return float(max(abs(lo), abs(hi)))


def _speed_weights(
    model: pin.Model, geom: pin.GeometryModel
) -> tuple[np.ndarray, dict[int, tuple[int, np.ndarray]]]:
    """(npairs, nv): for each pair, the bound on how fast its two geometries approach each
    other per unit |Δq_j| of each joint (the module's docstring): for a joint moving one of
    them and not the other, 1 (prismatic) or the smaller of the two geometries' distances
    from its axis (revolute: turning A about the axis moves it against B as turning B back
    about the same axis would).

    The distances are bounds for every configuration, by the triangle inequality along the
    chain: ``root[j]``, the lengths of the joint placements from the root to joint j (plus
    the stroke of the prismatic joints among them), bounds the distance between the origins
    of joint j and of any ancestor a by ``root[j] - root[a]``; a geometry is within its
    bounding sphere's reach of its own joint's origin.

    With them, per pair index, the :func:`_slab_table` of the pairs that have one."""
    objects = geom.geometryObjects
    root = np.zeros(model.njoints)  # [m]
    prismatic = [False] * model.njoints
    for j in range(1, model.njoints):
        prismatic[j] = model.joints[j].shortname().startswith("JointModelP")
        placement = float(np.linalg.norm(model.jointPlacements[j].translation))
        root[j] = root[model.parents[j]] + placement + _stroke(model, j)
    sphere = []  # [m] from its own joint's origin, the reach of each geometry
    for o in objects:
        c, radius = _bounding_sphere(o.geometry)
        sphere.append(float(np.linalg.norm(o.placement.act(c))) + radius)
    supports = [[j for j in model.supports[o.parentJoint] if j > 0] for o in objects]
    idx_v = [model.joints[j].idx_v for j in range(model.njoints)]
    weights = np.zeros((len(geom.collisionPairs), model.nv))
    axes = _revolute_axes(model)
    radial: dict[tuple[int, int], float] = {}  # (mover, joint): _radial_reach, once
    slabs: dict[int, tuple[int, np.ndarray]] = {}
    for k, p in enumerate(geom.collisionPairs):
        a, b = p.first, p.second
        common = set(supports[a]) & set(supports[b])
        c = max(common) if common else 0  # the deepest joint moving both
        for mover, other in ((a, b), (b, a)):
            jm, jo = objects[mover].parentJoint, objects[other].parentJoint
            for j in supports[mover]:
                if j in common:
                    continue  # moves both rigidly together
                if prismatic[j]:
                    weights[k, idx_v[j]] += 1.0
                    continue
                own = sphere[mover] + root[jm] - root[j]  # from joint j's origin
                theirs = sphere[other] + (root[jo] - root[c]) + (root[j] - root[c])
                if axes[j] is not None:
                    # a point moves at its distance from the axis (times |dq_j|)
                    if (mover, j) not in radial:
                        radial[mover, j] = _radial_reach(model, axes, objects[mover], j)
                    own = min(own, radial[mover, j])
                if model.parents[j] == 0 and axes[j] is not None:
                    # an axis fixed in the cell
                    if jo == 0:  # and a fixed geometry, its distance from the axis exact
                        if (other, j) not in radial:
                            radial[other, j] = _fixed_radial(model, axes, objects[other], j)
                        theirs = min(theirs, radial[other, j])
                        face = _over_face(model, geom, axes, mover, other, j, own, radial)
                        if face is not None:
                            table = _slab_table(model, geom, axes, mover, other, j, own, face)
                            if table is not None:
                                slabs[k] = table
                            # a turn about the axis does not change the distance (the
                            # tilt's share for an axis parallel only to rounding)
                            own = min(own, face[1] * own)
                weights[k, idx_v[j]] += min(own, theirs)
    return weights, slabs


_ALIGNED = 1e-9
"""[rad] A joint's axis this close to a box's axis counts as parallel to it."""


def _revolute_axes(model: pin.Model) -> list[np.ndarray | None]:
    """Per joint, its unit axis in its own frame when it turns about an axis through its
    origin (one degree of freedom, no translation: revolute, continuous or unaligned);
    else None (the universe, prismatic and other joints)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes: list[np.ndarray | None] = [None]
    for j in range(1, model.njoints):
        axes.append(None)
        if model.joints[j].nv != 1:
            continue
        J = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)
        v, w = J[:3, model.joints[j].idx_v], J[3:, model.joints[j].idx_v]
        if np.linalg.norm(v) <= 1e-12 and abs(np.linalg.norm(w) - 1.0) <= 1e-12:
            axes[j] = w / np.linalg.norm(w)
    return axes


def _hull_points(o: pin.GeometryObject) -> tuple[np.ndarray, float]:
    """Points (k, 3) in the frame of `o`'s joint and a pad [m]: every point of the geometry
    is within the pad of their convex hull (the vertices of a convex hull or a box, pad its
    swept-sphere radius; else the bounding sphere's centre, pad its radius)."""
    g = o.geometry
    if isinstance(g, coal.ConvexBase):
        local, pad = np.asarray(g.points(), float), float(g.getSweptSphereRadius())
    elif isinstance(g, coal.Box):
        h = np.asarray(g.halfSide, float)
        local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
        pad = float(g.getSweptSphereRadius())
    else:  # a mesh kept exact, a sphere, a cylinder: its bounding sphere
        c, radius = _bounding_sphere(g)
        local, pad = c[None], radius
    R, t = o.placement.rotation, o.placement.translation
    return local @ R.T + t, pad


def _radial_reach(
    model: pin.Model, axes: list[np.ndarray | None], o: pin.GeometryObject, j: int
) -> float:
    """[m] A bound, for every configuration, on the distance of the points of geometry `o`
    from the axis of joint `j` (``axes[j]``, in its frame, through its origin): exact for a
    geometry on joint `j` (the largest of its hull's vertices'); for one on a revolute child
    of `j`, each vertex turns on a circle about the child's axis, ``C + a cos u + b sin u``
    seen across j's axis, whose distance from it is at most ``sqrt(|C|^2 + 2 |(C.a, C.b)| +
    s^2)`` (``s`` the largest singular value of ``[a b]``: each term at its largest); +inf
    for any other."""
    jo, axis = o.parentJoint, axes[j]
    b = None if jo == j or model.parents[jo] != j else axes[jo]
    if jo != j and b is None:
        return float("inf")
    points, pad = _hull_points(o)

    def across(v):  # the components of (k, 3) vectors across j's axis
        return v - np.outer(v @ axis, axis)

    if jo == j:
        return float(np.linalg.norm(across(points), axis=1).max()) * (1 + 1e-12) + pad + 1e-12
    along = points @ b
    perp = points - np.outer(along, b)
    e2 = np.cross(b, perp)  # perp turned a quarter about b: the same length
    M = model.jointPlacements[jo]
    C = across(np.outer(along, b) @ M.rotation.T + M.translation)
    A, B = across(perp @ M.rotation.T), across(e2 @ M.rotation.T)
    aa, bb, ab = (A * A).sum(1), (B * B).sum(1), (A * B).sum(1)
    s2 = 0.5 * (aa + bb + np.sqrt((aa - bb) ** 2 + 4 * ab**2))
    cross = 2 * np.hypot((C * A).sum(1), (C * B).sum(1))
    reach = np.sqrt((C * C).sum(1) + cross + s2)
    return float(reach.max()) * (1 + 1e-12) + pad + 1e-12


def _fixed_radial(
    model: pin.Model, axes: list[np.ndarray | None], o: pin.GeometryObject, j: int
) -> float:
    """[m] The largest distance of the points of the fixed geometry `o` (on the universe)
    from the axis of joint `j`, a child of the universe (its axis stays where it is)."""
    points, pad = _hull_points(o)
    P = model.jointPlacements[j]
    w = P.rotation @ axes[j]
    rel = points - P.translation
    across = rel - np.outer(rel @ w, w)
    return float(np.linalg.norm(across, axis=1).max()) * (1 + 1e-12) + pad + 1e-12


def _over_face(
    model: pin.Model,
    geom: pin.GeometryModel,
    axes: list[np.ndarray | None],
    mover: int,
    other: int,
    j: int,
    own: float,
    radial: dict[tuple[int, int], float],
) -> tuple[int, float] | None:
    """``(k, tilt)`` when joint `j` (a child of the universe: its axis stays where it is)
    turns about an axis parallel to the axis k of the fixed box `other` (to within `tilt`
    [rad], at most :data:`_ALIGNED`) and geometry `mover` stays, in every configuration,
    over the box's faces across that axis (within their rectangle, seen along the axis:
    its distance from j's axis, ``radial[mover, j]``, with the tilt's share of `own`, its
    reach from j's origin); else None.

    Then the point of the box closest to any point of the mover lies straight along the axis
    from it, the distance's gradient is along the axis, and a turn about it does not change
    the distance: joint j's speed weight for the pair is 0 (the tilt times `own` for an
    axis parallel only to rounding)."""
    box = geom.geometryObjects[other]
    if not isinstance(box.geometry, coal.Box) or box.geometry.getSweptSphereRadius() != 0:
        return None
    P = model.jointPlacements[j]
    R, t = box.placement.rotation, box.placement.translation
    w_box = R.T @ (P.rotation @ axes[j])
    k = int(np.argmax(np.abs(w_box)))
    tilt = float(np.sqrt(max(0.0, 1.0 - w_box[k] ** 2)))
    if tilt > _ALIGNED:
        return None
    origin = R.T @ (P.translation - t)  # the axis's origin in the box's frame
    half = np.asarray(box.geometry.halfSide, float)
    reach = radial[mover, j] + 2 * tilt * own + 1e-9
    if all(abs(origin[i]) + reach <= half[i] for i in range(3) if i != k):
        return k, tilt
    return None


_SLAB_CELLS = 512
"""Cells of a turn of the joint in a :func:`_slab_table`."""


def _slab_table(
    model: pin.Model,
    geom: pin.GeometryModel,
    axes: list[np.ndarray | None],
    mover: int,
    other: int,
    j: int,
    own: float,
    face: tuple[int, float],
) -> tuple[int, np.ndarray] | None:
    """For a geometry `mover` on a revolute child c of joint `j`, over the face of the box
    `other` across j's axis (`face`, from :func:`_over_face`; `own` the mover's reach from
    j's origin): the distance between them is that of the mover's lowest vertex from the
    face (seen along the axis), which j does not change: a function of c's angle alone.
    ``(c's index in q, lb)``: ``lb[g]`` [m] a lower bound on the distance while c's angle is
    in the g-th of :data:`_SLAB_CELLS` cells of a turn (the vertices' heights at the cells'
    ends, less the most a vertex moves within half a cell; -inf where the mover may reach
    into the box's slab). Else None."""
    c = geom.geometryObjects[mover].parentJoint
    b = axes[c]
    if model.parents[c] != j or b is None or model.joints[c].nq != 1:
        return None
    k, tilt = face
    points, pad = _hull_points(geom.geometryObjects[mover])  # in c's frame
    along = points @ b
    perp = points - np.outer(along, b)
    rho = float(np.linalg.norm(perp, axis=1).max())
    turn = np.cross(b, perp)
    u = np.linspace(0.0, 2 * np.pi, _SLAB_CELLS, endpoint=False)
    # each vertex turned by u about c's axis (Rodrigues), in c's parent j's frame at q_j = 0,
    # then its coordinate along the box's axis k
    M, P, box = model.jointPlacements[c], model.jointPlacements[j], geom.geometryObjects[other]
    R_box_j = box.placement.rotation.T @ P.rotation
    e = (R_box_j @ M.rotation)[k]  # the box's axis k in c's frame, as a row
    base = float(
        R_box_j[k] @ M.translation
        + (box.placement.rotation.T @ (P.translation - box.placement.translation))[k]
    )
    heights = (
        base
        + (along * float(e @ b))[:, None]
        + np.outer(perp @ e, np.cos(u))
        + np.outer(turn @ e, np.sin(u))
    )
    low, high = heights.min(axis=0), heights.max(axis=0)
    # within a cell a vertex moves at most rho * half the cell; the tilt, the pad
    slack = rho * np.pi / _SLAB_CELLS + pad + 2 * tilt * own + 1e-9
    low = np.minimum(low, np.roll(low, -1)) - slack
    high = np.maximum(high, np.roll(high, -1)) + slack
    half = float(np.asarray(box.geometry.halfSide, float)[k])
    lb = np.where(low > half, low - half, np.where(high < -half, -half - high, -np.inf))
    return model.joints[c].idx_q, lb
