"""Loading a robot: its name or path resolved by the catalog, its URDF checked, the
Pinocchio model built (locked and mimic joints held fixed), and everything that does not
depend on the tool gathered in one immutable :class:`RobotDefinition`."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import RobotLoadError, UnknownFrameError
from ..units import from_deg_mm
from .catalog import RobotSpec, resolve_package_uri, resolve_robot
from .chain import Chain
from .joints import Joints
from .tool import Tool
from .urdf import read_urdf

__all__ = ["RobotDefinition", "load_definition"]


@dataclass(frozen=True, eq=False)
class RobotDefinition:
    """What a loaded robot is, whatever its tool. Never changed after loading."""

    name: str
    """Robot name (folder name, or the URDF file's stem)."""
    description: str
    urdf_path: Path | None
    """The URDF the model was built from, or None."""
    mesh_uris: tuple[str, ...]
    """Every visual mesh filename of the URDF, as written."""
    locked_joints: dict[str, float]
    """URDF joints held fixed (not in the joint vector), name -> value [rad or m]."""
    joints: Joints
    """The moving joints: names, kinds, limits, home."""
    model: pin.Model
    """The Pinocchio model (never modified: every tool works on a copy)."""
    frame_names: tuple[str, ...]
    """Every frame of the model (links, joints, fixed frames)."""
    default_tool: Tool
    """The TCP the robot was loaded with."""
    industrial_6r: bool = False
    """A 6R arm whose axes 2 and 3 are parallel (the industrial geometry, UR included): its
    singularities are named wrist, elbow and shoulder."""
    views: dict = field(default_factory=dict, repr=False)
    """Cache: tool -> the robot with that tool (an implementation detail, not state)."""
    views_lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def mesh_paths(self) -> list[Path]:
        """Files the URDF's visual meshes resolve to (some may be missing)."""
        if self.urdf_path is None:
            return []
        return [resolve_package_uri(u, self.urdf_path) for u in self.mesh_uris]


def load_definition(
    spec: str | Path, *, tcp_frame: str | None = None, tool: np.ndarray | None = None
) -> RobotDefinition:
    """Resolve `spec` (a robot name, a folder with a ``robot.toml``, or a URDF path), check
    its URDF and build its model.

    Raises:
        RobotLoadError: unknown name (listing the available ones), missing or malformed
            URDF (naming the file and the problem).
        UnknownFrameError: `tcp_frame` is not a frame of the model.
        InvalidInputError: `tool` is not a 4x4 transform.
    """
    return _from_spec(resolve_robot(spec), tcp_frame=tcp_frame, tool=tool)


def _from_spec(rs: RobotSpec, *, tcp_frame, tool) -> RobotDefinition:
    info = read_urdf(rs.urdf_path)
    try:
        model = pin.buildModelFromXML(info.xml)
    except Exception as exc:  # Pinocchio raises plain RuntimeError/ValueError
        raise RobotLoadError(
            f"{rs.urdf_path}: Pinocchio cannot build a model: {exc}", spec=rs.name
        ) from exc
    kinds = {j.name: j.type for j in info.joints}
    locked = dict(rs.locked_joints)
    for j in info.joints:
        if j.mimic is not None and j.name not in locked:
            locked[j.name] = 0.0  # mimic joints follow another joint: hold them
    if locked:
        unknown = [n for n in locked if not model.existJointName(n)]
        if unknown:
            raise RobotLoadError(
                f"{rs.urdf_path}: locked joints {unknown} are not joints of the model",
                spec=rs.name,
            )
        q_ref = pin.neutral(model)
        ids = []
        for n, v in locked.items():
            jid = model.getJointId(n)
            q_ref[model.joints[jid].idx_q] = v
            ids.append(jid)
        model = pin.buildReducedModel(model, ids, q_ref)
    names = list(model.names)[1:]
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        if jm.nq != 1 or jm.nv != 1:
            raise RobotLoadError(
                f"{rs.urdf_path}: joint {model.names[jid]!r} ({jm.shortname()}) is not a "
                "one-axis revolute or prismatic joint",
                spec=rs.name,
            )
    joint_kinds = tuple(kinds[n] for n in names)
    revolute = [k == "revolute" for k in joint_kinds]
    acc = np.array(
        [rs.acceleration_limits.get(n, rs.acceleration_limits.get("default", 10.0)) for n in names]
    )
    if np.any(acc <= 0):
        raise RobotLoadError(f"{rs.name}: acceleration limits must be positive", spec=rs.name)
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    if rs.home_deg_mm is not None:
        if len(rs.home_deg_mm) != len(names):
            raise RobotLoadError(
                f"{rs.name}: 'home' has {len(rs.home_deg_mm)} values, the robot has "
                f"{len(names)} joints",
                spec=rs.name,
            )
        home = from_deg_mm(rs.home_deg_mm, revolute)
    else:
        home = np.clip(np.zeros(len(names)), lower, upper)
    joints = Joints(
        names=tuple(names),
        kinds=joint_kinds,
        lower=lower,
        upper=upper,
        velocity=np.array(model.velocityLimit, dtype=float),
        acceleration=acc,
        home=home,
    )
    frame = tcp_frame or rs.tcp_frame
    if frame is None:
        frame = "tool0" if model.existFrame("tool0") else model.frames[len(model.frames) - 1].name
    frame_names = tuple(f.name for f in model.frames)
    definition = RobotDefinition(
        name=rs.name,
        description=rs.description,
        urdf_path=rs.urdf_path,
        mesh_uris=tuple(info.mesh_uris),
        locked_joints=locked,
        joints=joints,
        model=model,
        frame_names=frame_names,
        default_tool=_tool(frame, tool, frame_names),
    )
    return _with_geometry(definition)


def _tool(frame: str, offset, frame_names) -> Tool:
    if frame not in frame_names:
        raise UnknownFrameError(frame, frame_names)
    return Tool(frame) if offset is None else Tool(frame, offset)


def _with_geometry(d: RobotDefinition) -> RobotDefinition:
    """The definition with :attr:`RobotDefinition.industrial_6r` found from the axes."""
    j = d.joints
    if j.dof != 6 or not all(j.revolute):
        return d
    q = j.clip(np.random.default_rng(1).uniform(-1, 1, 6))
    axes, _ = Chain(d.model, d.default_tool).joint_axes(q)
    parallel = bool(np.linalg.norm(np.cross(axes[1], axes[2])) <= 1e-6)
    return replace(d, industrial_6r=parallel)
