"""Loading a robot: its name or path resolved by the catalog, its URDF checked, the
Pinocchio model built (locked and mimic joints held fixed), and everything that does not
depend on the tool gathered in one immutable :class:`RobotDefinition`.

A tree-shaped robot (two arms on a torso, an arm on a legged or wheeled base, a humanoid) is
reduced to one chain: the joints from the root to the TCP frame. Every other joint is held
fixed (at 0, or the nearest value within its limits), so the planner sees exactly the arm.
The TCP frame is the one asked for (``tcp_frame``, the robot.toml's), else ``tool0``, else the
tip of the longest chain that is not a hand or a gripper (ties broken by joint name); which
chain was chosen is said in :attr:`RobotDefinition.notes`.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import RobotLoadError, UnknownFrameError
from ..units import from_deg_mm
from .catalog import RobotSpec, resolve_package_uri, resolve_robot, toml_key_line
from .joints import Joints
from .serial import SerialChain, SerialModel, serial_model
from .tool import Tool
from .urdf import UrdfInfo, read_urdf

if TYPE_CHECKING:
    import pinocchio as pin

    from .chain import Chain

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
    built_model: Callable[[], pin.Model] | pin.Model
    """The Pinocchio model, or what builds it on first use of :attr:`model` (a serial arm
    loaded without Pinocchio, :attr:`serial`)."""
    frame_names: tuple[str, ...]
    """Every frame of the model (links, joints, fixed frames)."""
    default_tool: Tool
    """The TCP the robot was loaded with."""
    spec: RobotSpec | None = None
    """What the robot was loaded from (to load another chain of the same robot)."""
    notes: tuple[str, ...] = ()
    """What loading decided that a user should know (the chain chosen on a tree-shaped
    robot, a floating base held fixed), one sentence each."""
    chain_frames: frozenset[str] | None = None
    """Tree-shaped robots: the frames a TCP may be on (those of the chosen chain, before it
    and after it); None: every frame (a serial robot)."""
    chain_description: str = ""
    """Tree-shaped robots: the chosen chain in words, e.g. 'base → j1 → … → j7 → tip (7
    joints)'."""
    industrial_6r: bool = False
    """A 6R arm whose axes 2 and 3 are parallel (the industrial geometry, UR included): its
    singularities are named wrist, elbow and shoulder."""
    serial: SerialModel | None = None
    """A closed-form arm loaded without Pinocchio: its kinematics from the URDF (every tool
    of it is a :class:`~pendant.kinematics.serial.SerialChain`); None: Pinocchio's."""
    views: dict = field(default_factory=dict, repr=False)
    """Cache: tool -> the robot with that tool (an implementation detail, not state)."""
    views_lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    model_lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model (never modified: every tool works on a copy); built on the
        first call for an arm loaded without it."""
        model = self.built_model
        if callable(model):
            with self.model_lock:
                if callable(self.built_model):
                    object.__setattr__(self, "built_model", self.built_model())
                model = self.built_model
        return model

    def chain_for(self, tool: Tool) -> Chain | SerialChain:
        """The kinematics of the TCP `tool` (whose frame the caller has checked)."""
        if self.serial is not None:
            return SerialChain(self.serial, tool, lambda: self.model)
        from .chain import Chain

        return Chain(self.model, tool)

    def mesh_paths(self) -> list[Path]:
        """Files the URDF's visual meshes resolve to (some may be missing)."""
        if self.urdf_path is None:
            return []
        return [resolve_package_uri(u, self.urdf_path) for u in self.mesh_uris]


def load_definition(
    spec: str | Path | RobotSpec,
    *,
    tcp_frame: str | None = None,
    tool: np.ndarray | None = None,
) -> RobotDefinition:
    """Resolve `spec` (a robot name, a folder with a ``robot.toml``, a URDF path, or a
    resolved :class:`RobotSpec`), check its URDF and build its model. On a tree-shaped
    robot, `tcp_frame` also chooses the chain (see the module's docstring).

    Raises:
        RobotLoadError: unknown name (listing the available ones), missing or malformed
            URDF (naming the file and the problem).
        UnknownFrameError: `tcp_frame` is not a frame of the model.
        InvalidInputError: `tool` is not a 4x4 transform.
    """
    rs = spec if isinstance(spec, RobotSpec) else resolve_robot(spec)
    return _from_spec(rs, tcp_frame=tcp_frame, tool=tool)


_HAND = re.compile(r"finger|gripper|hand|thumb|palm|wheel|caster", re.IGNORECASE)
"""Joint names of hands, grippers and wheels: not counted for the default chain."""
_TIP = re.compile(r"tcp|tool|grasp|end_effector|ee_link|flange", re.IGNORECASE)
"""Frame names preferred as the TCP at the tip of the default chain."""


def _build_model(rs: RobotSpec, info: UrdfInfo) -> pin.Model:
    import pinocchio as pin

    try:
        return pin.buildModelFromXML(info.xml)
    except Exception as exc:  # Pinocchio raises plain RuntimeError/ValueError
        raise RobotLoadError(
            f"{rs.urdf_path}: Pinocchio cannot build a model: {exc}", spec=rs.name
        ) from exc


def _from_spec(rs: RobotSpec, *, tcp_frame, tool) -> RobotDefinition:
    info = read_urdf(rs.urdf_path)
    definition = _without_pinocchio(rs, info, tcp_frame=tcp_frame, tool=tool)
    if definition is not None:
        return definition
    import pinocchio as pin

    model = _build_model(rs, info)
    kinds = {j.name: j.type for j in info.joints}
    locked = dict(rs.locked_joints)
    for j in info.joints:
        if j.mimic is not None and j.name not in locked:
            locked[j.name] = 0.0  # mimic joints follow another joint: hold them
    unknown = [n for n in locked if not model.existJointName(n)]
    if unknown:
        raise RobotLoadError(
            f"{rs.urdf_path}: locked joints {unknown} are not joints of the model",
            spec=rs.name,
        )
    unknown = [n for n in rs.velocity_limits if n != "default" and n not in kinds]
    if unknown:
        raise RobotLoadError(
            f"{rs.name}: [velocity_limits] names {unknown}, which are not moving joints of "
            f"{rs.urdf_path.name}",
            spec=rs.name,
        )
    notes = []
    if info.fixed_bases:
        notes.append(
            f"joint(s) {', '.join(info.fixed_bases)} (floating or planar) held fixed: the base "
            "is fixed at the origin"
        )
    frame = tcp_frame or rs.tcp_frame
    if frame is not None and not model.existFrame(frame):
        raise UnknownFrameError(frame, [f.name for f in model.frames])
    moving = [jid for jid in range(1, model.njoints) if model.names[jid] not in locked]
    if not moving:
        raise RobotLoadError(f"{rs.urdf_path}: every joint is locked: nothing moves", spec=rs.name)
    tree = not set(moving) <= set(max((model.supports[j] for j in moving), key=len))
    if frame is None:
        if model.existFrame("tool0"):
            frame = "tool0"
        elif tree:
            frame = _default_tip(model, moving)
        else:
            frame = model.frames[len(model.frames) - 1].name
    chain_frames, chain_description = None, ""
    if tree:
        chain = _chain_to(model, frame, moving)
        if not chain:
            raise UnknownFrameError(
                frame,
                [f.name for f in model.frames],
                reason=f"frame {frame!r} is not moved by any joint of {rs.name}: a TCP must be",
            )
        chain_frames = _frames_along(model, chain, moving)
        chain_description = _describe(model, info, chain, frame)
        for jid in moving:
            if jid not in chain:
                iq = model.joints[jid].idx_q
                lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
                locked[model.names[jid]] = float(np.clip(0.0, lo, hi))
        notes.append(
            f"tree-shaped robot: using the chain {chain_description}; the other "
            f"{len(moving) - len(chain)} joints are held fixed; choose another chain with "
            "--tcp FRAME or TOOL FRAME"
        )
    _check_limits_of_moving_joints(rs, info, {n for n in kinds if n not in locked})
    if locked:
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
    joints = _joints(
        rs,
        names,
        tuple(kinds[n] for n in names),
        np.array(model.lowerPositionLimit, dtype=float),
        np.array(model.upperPositionLimit, dtype=float),
        np.array(model.velocityLimit, dtype=float),
    )
    frame_names = tuple(f.name for f in model.frames)
    if rs.controller is not None:
        _check_controller(rs, list(frame_names), _parent_joint(model), model.njoints - 1)
    definition = RobotDefinition(
        name=rs.name,
        description=rs.description,
        urdf_path=rs.urdf_path,
        mesh_uris=tuple(info.mesh_uris),
        locked_joints=locked,
        joints=joints,
        built_model=model,
        frame_names=frame_names,
        default_tool=_tool(frame, tool, frame_names),
        spec=rs,
        notes=tuple(notes),
        chain_frames=chain_frames,
        chain_description=chain_description,
    )
    return _with_geometry(definition)


def _joints(rs: RobotSpec, names, joint_kinds, lower, upper, velocity) -> Joints:
    """The moving joints: the URDF's limits with the robot.toml's velocity and acceleration
    limits and home."""
    revolute = [k == "revolute" for k in joint_kinds]
    acc = np.array(
        [rs.acceleration_limits.get(n, rs.acceleration_limits.get("default", 10.0)) for n in names]
    )
    if np.any(acc <= 0):
        raise RobotLoadError(f"{rs.name}: acceleration limits must be positive", spec=rs.name)
    velocity = np.array(velocity, dtype=float)
    for i, n in enumerate(names):
        given = rs.velocity_limits.get(n, rs.velocity_limits.get("default"))
        if given is not None:
            if given <= 0:
                raise RobotLoadError(
                    f"{rs.name}: [velocity_limits] {n} must be positive [deg/s or mm/s], "
                    f"got {given:g}",
                    spec=rs.name,
                )
            velocity[i] = float(from_deg_mm([given], [revolute[i]])[0])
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
    return Joints(
        names=tuple(names),
        kinds=tuple(joint_kinds),
        lower=lower,
        upper=upper,
        velocity=velocity,
        acceleration=acc,
        home=home,
    )


def _without_pinocchio(rs: RobotSpec, info: UrdfInfo, *, tcp_frame, tool) -> RobotDefinition | None:
    """The definition of a six-axis serial arm of revolute joints from its URDF alone
    (:mod:`pendant.kinematics.serial`; the closed form of the UR and spherical-wrist arms is
    recognised from its screws), its Pinocchio model built on first use; None for every
    other robot, or when anything is wrong (the Pinocchio path then says what)."""
    if rs.locked_joints or info.fixed_bases:
        return None
    serial = serial_model(info)
    if serial is None or serial.dof != 6:
        return None
    names = serial.frame_names
    if any(n != "default" and n not in serial.joint_names for n in rs.velocity_limits):
        return None
    frame = tcp_frame or rs.tcp_frame or ("tool0" if "tool0" in names else names[-1])
    if frame not in names or serial.parent_joint(frame) != serial.dof:
        return None
    _check_limits_of_moving_joints(rs, info, set(serial.joint_names))
    joints = _joints(
        rs,
        serial.joint_names,
        ("revolute",) * serial.dof,
        serial.lower.copy(),
        serial.upper.copy(),
        serial.velocity,
    )
    if rs.controller is not None:
        _check_controller(rs, names, serial.parent_joint, serial.dof)
    definition = RobotDefinition(
        name=rs.name,
        description=rs.description,
        urdf_path=rs.urdf_path,
        mesh_uris=tuple(info.mesh_uris),
        locked_joints={},
        joints=joints,
        built_model=lambda: _build_model(rs, info),
        frame_names=names,
        default_tool=_tool(frame, tool, names),
        spec=rs,
        serial=serial,
        industrial_6r=bool(np.linalg.norm(np.cross(serial.axes0[1], serial.axes0[2])) <= 1e-6),
    )
    return definition


def _parent_joint(model) -> Callable[[str], int]:
    return lambda frame: model.frames[model.getFrameId(frame)].parentJoint


def _check_controller(
    rs: RobotSpec, names, parent_joint: Callable[[str], int], n_joints: int
) -> None:
    """The robot.toml's ``[controller]`` against the (reduced) model: one axis per moving
    joint, a ``base_frame`` fixed to the root, a ``flange_frame`` on the last link (moved by
    every joint)."""
    ctrl = rs.controller

    def bad(what: str, key: str) -> RobotLoadError:
        line = toml_key_line(rs.toml_path, "controller", key) if rs.toml_path else None
        where = f"{rs.toml_path}:{line}" if line is not None else f"{rs.toml_path or rs.name}"
        return RobotLoadError(f"{where}: [controller] {what}", spec=rs.name)

    if len(ctrl.axis_sign) != n_joints:
        raise bad(f"has {len(ctrl.axis_sign)} axes, the robot has {n_joints} joints", "axis_sign")
    for key, frame, joint, where in (
        ("base_frame", ctrl.base_frame, 0, "fixed to the URDF's root (no joint moves it)"),
        ("flange_frame", ctrl.flange_frame, n_joints, "on the arm's last link"),
    ):
        if frame is None:
            continue
        if frame not in names:
            raise bad(
                f"{key} {frame!r} is not a frame of the URDF; its frames: "
                + ", ".join(dict.fromkeys(names[1:])),
                key,
            )
        if parent_joint(frame) != joint:
            raise bad(f"{key} {frame!r} must be {where}", key)


def _default_tip(model: pin.Model, moving: list[int]) -> str:
    """The TCP frame of a tree-shaped robot when none is asked for: the tip of the chain with
    the most moving joints from the root, not counting chains through a hand, a gripper or a
    wheel (ties: the first joint name); at the tip, a frame named like a tool (tcp, tool,
    grasp, end_effector, ...), else the one farthest down the fixed joints (ties: by name)."""
    import pinocchio as pin

    moving_set = set(moving)

    def depth(jid: int, *, any_name: bool) -> int:
        support = [j for j in model.supports[jid] if j in moving_set]
        if not any_name and any(_HAND.search(model.names[j]) for j in support):
            return -1
        return len(support)

    arms = [j for j in moving if depth(j, any_name=False) > 0]
    any_name = not arms  # a robot of hands only: its longest chain all the same
    tip = min(arms or moving, key=lambda j: (-depth(j, any_name=any_name), model.names[j]))

    def hops(fid: int) -> int:
        n = 0
        while model.frames[fid].type != pin.FrameType.JOINT and n < len(model.frames):
            fid = model.frames[fid].parentFrame
            n += 1
        return n

    frames = [
        fid
        for fid, f in enumerate(model.frames)
        if f.parentJoint == tip and f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
    ]
    if not frames:  # Pinocchio gives every link a body frame; never empty in practice
        return model.names[tip]
    best = min(
        frames,
        key=lambda f: (not _TIP.search(model.frames[f].name), -hops(f), model.frames[f].name),
    )
    return model.frames[best].name


def _chain_to(model: pin.Model, frame: str, moving: list[int]) -> list[int]:
    """The moving joints from the root to `frame`, root first."""
    from .chain import frame_id

    moving_set = set(moving)
    parent = model.frames[frame_id(model, frame)].parentJoint
    return [j for j in model.supports[parent] if j in moving_set]


def _frames_along(model: pin.Model, chain: list[int], moving: list[int]) -> frozenset[str]:
    """The frames whose moving joints from the root are the start of `chain` or `chain`
    followed by more (joints past the tip, held fixed): the frames a TCP may be on."""
    moving_set = set(moving)
    n = len(chain)
    out = set()
    for f in model.frames:
        path = [j for j in model.supports[f.parentJoint] if j in moving_set]
        if path == chain[: len(path)] or path[:n] == chain:
            out.add(f.name)
    return frozenset(out)


def _describe(model: pin.Model, info: UrdfInfo, chain: list[int], frame: str) -> str:
    """'root → j1 → j2 → … → j7 → frame (7 joints)'."""
    names = [model.names[j] for j in chain]
    shown = names if len(names) <= 4 else [names[0], names[1], "…", names[-1]]
    return f"{' → '.join([info.root_link, *shown, frame])} ({len(names)} joints)"


def _check_limits_of_moving_joints(rs: RobotSpec, info: UrdfInfo, moving: set[str]) -> None:
    """Refuse the robot if a joint it moves has unusable limits in the URDF (and none from
    the robot.toml), saying what to do."""
    for j in info.joints:
        problem = info.limit_problems.get(j.name)
        if j.name not in moving or problem is None:
            continue
        kind, message = problem
        where = f"{rs.urdf_path}: {message}"
        if kind == "velocity":
            if j.name in rs.velocity_limits or "default" in rs.velocity_limits:
                continue
            unit = "mm/s" if j.type == "prismatic" else "deg/s"
            if rs.toml_path is not None:
                todo = f"add it to {rs.toml_path}: [velocity_limits] {j.name} = ... [{unit}]"
            else:
                todo = (
                    "write a robot.toml in a folder of its own giving velocity limits "
                    f'(urdf = "{rs.urdf_path}", then [velocity_limits] {j.name} = ... '
                    f"[{unit}], or default = ...) and load that folder instead"
                )
            raise RobotLoadError(
                f"{where}: a joint that moves needs a positive velocity limit; {todo}",
                spec=rs.name,
            )
        raise RobotLoadError(
            f"{where}; fix the URDF, or hold the joint fixed with [locked_joints] "
            f"{j.name} = ... in a robot.toml",
            spec=rs.name,
        )


def _tool(frame: str, offset, frame_names) -> Tool:
    if frame not in frame_names:
        raise UnknownFrameError(frame, frame_names)
    return Tool(frame) if offset is None else Tool(frame, offset)


def _with_geometry(d: RobotDefinition) -> RobotDefinition:
    """The definition with :attr:`RobotDefinition.industrial_6r` found from the axes."""
    j = d.joints
    if j.dof != 6 or not all(j.revolute):
        return d
    from .chain import Chain

    q = j.clip(np.random.default_rng(1).uniform(-1, 1, 6))
    axes, _ = Chain(d.model, d.default_tool).joint_axes(q)
    parallel = bool(np.linalg.norm(np.cross(axes[1], axes[2])) <= 1e-6)
    return replace(d, industrial_6r=parallel)
