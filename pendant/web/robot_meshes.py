"""The robot in the 3D scene: its URDF meshes under a tree of joint frames, posed from
Pinocchio's joint values, plus a tinted copy for the singularity overlay.

Built like :class:`viser.extras.ViserUrdf` (which it reads for the naming of the scene tree),
but posed by its own fast path: only the frames of moving joints are sent, revolute joints
send their rotation only, and the transforms are computed directly from the joint origins and
axes (no yourdfpy scene-graph update). That is about five times cheaper than
``ViserUrdf.update_cfg``, which matters at 60 scene updates a second.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser

from ..kinematics import Robot
from ..transforms import quaternion_from_rotation
from .robot_drawing import RobotDrawing, UrdfJoint, load_drawing, scene_name

__all__ = ["RobotMeshes", "GhostArm", "TINT_COLORS"]

TINT_COLORS = {"warning": (255, 176, 0), "danger": (230, 30, 30)}
"""Overlay colours of the robot near a singularity (RGB)."""


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    """'revolute', 'prismatic' or 'fixed'."""
    origin_wxyz: tuple[float, float, float, float]
    origin_position: np.ndarray
    origin_rotation: np.ndarray
    axis: np.ndarray
    source: int | None
    """Index in Pinocchio's joint vector of the joint that drives it, or None."""
    multiplier: float = 1.0
    offset: float = 0.0
    """q = multiplier * q[source] + offset (mimic joints; 1 and 0 otherwise)."""


class RobotMeshes:
    """The robot's meshes in the scene.

    Args:
        server: The viser server.
        robot: The robot (its URDF's drawing: :func:`~pendant.web.robot_drawing.load_drawing`).
        root: Scene name of the robot's root frame (created here).
        geometry: 'visual' (the URDF's visual meshes) or 'collision' (its collision meshes,
            much lighter, used by the browser tests); falls back to the visual meshes when the
            URDF has no collision geometry.
        tint: Also build the tinted copy used by :meth:`set_tint`.

    Raises:
        RobotLoadError: a mesh of the URDF is not a mesh file pendant reads (a FIFO, a
            device, ``/etc/passwd``: see :func:`~pendant.kinematics.catalog.mesh_file_problem`)
            or cannot be parsed; the message names the URDF and the mesh. (A missing mesh
            is left out of the drawing, as yourdfpy does; :meth:`Robot.check_meshes` refuses
            those of the visual geometry before a server is started.)
    """

    def __init__(
        self,
        server: viser.ViserServer,
        robot: Robot,
        *,
        root: str = "/robot",
        geometry: str = "visual",
        tint: bool = True,
    ):
        if geometry not in ("visual", "collision"):
            raise ValueError(f"geometry must be 'visual' or 'collision', got {geometry!r}")
        self._server = server
        self._robot = robot
        self._root = root
        self.root_frame = server.scene.add_frame(root, show_axes=False)
        self._tint_frame = None
        self._frames: list[list] = []  # per copy: frame handle per joint
        self._meshes: list[tuple[str, object]] = []  # (link, handle) of the robot's own copy
        self._tint_meshes: list[tuple[str, object]] = []  # (link, handle) of the tinted copy
        self._tint_level: str | None = None
        self._link_tints: dict[str, str] = {}
        self._shown: dict[str, str] | None = None  # per link: its tint now (None: untinted)
        self._q: np.ndarray | None = None
        self._joints: list[_Joint] = []
        self._drawing: RobotDrawing | None = None
        self._light = None
        if robot.urdf_path is None:
            return
        path = Path(robot.urdf_path)
        drawing = load_drawing(path, robot.name, geometry)
        if geometry == "collision" and not drawing.meshes:
            self._light = drawing = load_drawing(path, robot.name, "visual")
        self._joints = _joints(drawing.joints, robot)
        self._drawing = drawing  # for ghost copies (:meth:`ghost`)
        self._frames.append(self._build(drawing, root, color=None))
        if tint:
            self._tint_frame = server.scene.add_frame(
                root + "_tint", show_axes=False, visible=False
            )
            self._frames.append(self._build(drawing, root + "_tint", color=TINT_COLORS["warning"]))
        self.set_q(robot.home)

    # ------------------------------------------------------------ building
    def ghost(self, root: str, *, color, opacity: float) -> GhostArm:
        """Another copy of the robot under `root`, of one translucent colour (RGB, opacity
        in (0, 1]), posed on its own and hidden at first: an arm configuration shown beside
        the robot. Drawn with the URDF's collision meshes where it has them (a UR5's are 25
        times lighter than its visual ones, and a translucent copy shows no detail), read
        once for every copy."""
        frame = self._server.scene.add_frame(root, show_axes=False, visible=False)
        frames, meshes = [], []
        drawing = self._light_drawing()
        if drawing is not None:
            frames = self._build(drawing, root, color=color, opacity=opacity, out=meshes)
        return GhostArm(self, frame, frames, [m for _, m in meshes])

    def _light_drawing(self) -> RobotDrawing | None:
        """The drawing of the lightest geometry of the robot: the collision meshes (read at
        the first call), else the drawn ones; None without a URDF."""
        if self._drawing is None or self._drawing.collision:
            return self._drawing
        if self._light is None:
            light = load_drawing(Path(self._robot.urdf_path), self._robot.name, "collision")
            self._light = light if light.meshes else self._drawing
        return self._light

    def _build(self, drawing: RobotDrawing, root: str, *, color, opacity=None, out=None) -> list:
        frames = [
            self._server.scene.add_frame(
                scene_name(root, name),
                show_axes=False,
                wxyz=j.origin_wxyz,
                position=j.origin_position,
            )
            for j, name in zip(self._joints, drawing.frames, strict=True)
        ]
        for mesh in drawing.meshes:
            name = scene_name(root, mesh.name)
            if color is None:
                # the GLB of trimesh's export, as add_mesh_trimesh sends it
                self._meshes.append((mesh.link, self._server.scene.add_glb(name, mesh.glb)))
            else:
                handle = self._server.scene.add_mesh_simple(
                    name,
                    mesh.vertices,
                    mesh.faces,
                    color=color,
                    opacity=opacity,
                    flat_shading=False,
                    cast_shadow=opacity is None,
                    receive_shadow=opacity is None,
                )
                (self._tint_meshes if out is None else out).append((mesh.link, handle))
        return frames

    # ------------------------------------------------------------ posing
    def set_q(self, q: np.ndarray) -> None:
        """Pose the robot at joint values `q` [rad or m] (Pinocchio's joint order)."""
        self._q = np.array(q, dtype=float)
        copies = self._frames[:1] if not self._shown else self._frames
        poses = self.joint_poses(self._q)
        for frames in copies:
            for (wxyz, position), frame in zip(poses, frames, strict=True):
                if wxyz is not None:
                    frame.wxyz = wxyz
                if position is not None:
                    frame.position = position

    def joint_poses(self, q: np.ndarray) -> list[tuple]:
        """Per URDF joint: (wxyz, position) of its child frame in its parent frame, each None
        when it does not depend on q (fixed joints; the position of a revolute joint)."""
        out = []
        for j in self._joints:
            if j.source is None or j.kind == "fixed":
                out.append((None, None))
                continue
            v = j.multiplier * float(q[j.source]) + j.offset
            if j.kind == "revolute":
                s, c = math.sin(v / 2), math.cos(v / 2)
                out.append((_qmul(j.origin_wxyz, (c, *(j.axis * s))), None))
            else:  # prismatic
                out.append((None, j.origin_position + j.origin_rotation @ (j.axis * v)))
        return out

    def set_tint(self, level: str | None) -> None:
        """Show the robot tinted for a singularity: 'warning' (amber), 'danger' (red), or
        None for its own colours (links tinted by :meth:`set_link_tints` stay tinted)."""
        if level not in (None, *TINT_COLORS):
            raise ValueError(f"unknown tint {level!r}")
        self._tint_level = level if self._tint_frame is not None else None
        self._show_tints()

    def set_link_tints(self, levels: Mapping[str, str]) -> None:
        """Tint single links, by name: 'warning' (amber) or 'danger' (red), e.g. those close
        to or touching a cell object; the others keep their colours (or the singularity
        tint, whichever is the worse)."""
        for level in levels.values():
            if level not in TINT_COLORS:
                raise ValueError(f"unknown tint {level!r}")
        self._link_tints = dict(levels) if self._tint_frame is not None else {}
        self._show_tints()

    def _show_tints(self) -> None:
        rank = {None: 0, "warning": 1, "danger": 2}
        shown = {}
        for link, _ in self._tint_meshes:
            a, b = self._tint_level, self._link_tints.get(link)
            level = a if rank[a] >= rank[b] else b
            if level is not None:
                shown[link] = level
        if shown == (self._shown or {}):
            return
        previous, self._shown = self._shown, shown
        whole = self._tint_level is not None
        with self._server.atomic():
            if shown and not previous and self._q is not None:
                self.set_q(self._q)  # bring the hidden copy to the current pose
            for link, m in self._tint_meshes:
                level = shown.get(link)
                if level is not None and m.color != TINT_COLORS[level]:
                    m.color = TINT_COLORS[level]
                if m.visible != (level is not None):
                    m.visible = level is not None
            for link, m in self._meshes:
                own = whole or link not in shown
                if m.visible != own:
                    m.visible = own
            self._tint_frame.visible = bool(shown)
            self.root_frame.visible = not whole

    def link_tint(self, link: str) -> str | None:
        """The tint a link is drawn with now ('warning', 'danger'), or None."""
        return (self._shown or {}).get(link)

    @property
    def tint(self) -> str | None:
        return self._tint_level


class GhostArm:
    """A translucent copy of the robot (:meth:`RobotMeshes.ghost`): posed, shown and
    hidden on its own; its meshes can be clicked."""

    def __init__(self, meshes: RobotMeshes, frame, frames: list, handles: list):
        self._owner = meshes
        self.root_frame = frame
        self._frames = frames
        self.meshes = handles
        """Its mesh handles (``on_click``, ``color``)."""
        self.q: np.ndarray | None = None
        """The joint values it is shown at [rad or m], None before the first pose."""

    def set_q(self, q: np.ndarray) -> None:
        """Pose it at joint values `q` (Pinocchio's joint order); only what changed is sent."""
        q = np.array(q, dtype=float)
        if self.q is not None and np.array_equal(q, self.q):
            return
        self.q = q
        for (wxyz, position), frame in zip(self._owner.joint_poses(q), self._frames, strict=True):
            if wxyz is not None:
                frame.wxyz = wxyz
            if position is not None:
                frame.position = position

    @property
    def visible(self) -> bool:
        return bool(self.root_frame.visible)

    @visible.setter
    def visible(self, value: bool) -> None:
        if bool(self.root_frame.visible) != bool(value):
            self.root_frame.visible = bool(value)

    def set_color(self, color) -> None:
        """Colour every mesh (RGB), sending only a change."""
        color = tuple(int(v) for v in color)
        for m in self.meshes:
            if tuple(int(v) for v in m.color) != color:
                m.color = color


def _qmul(a, b) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _joints(joints: tuple[UrdfJoint, ...], robot: Robot) -> list[_Joint]:
    index = {n: i for i, n in enumerate(robot.joint_names)}
    locked = _locked_values(robot)
    out = []
    for j in joints:
        origin = j.origin
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        axis = axis / max(float(np.linalg.norm(axis)), 1e-12)
        kind = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}.get(
            j.kind, "fixed"
        )
        if j.kind not in ("revolute", "continuous", "prismatic", "fixed"):
            warnings.warn(f"{j.name}: {j.kind} joints are drawn fixed", stacklevel=2)
        source, mult, offset = index.get(j.name), 1.0, 0.0
        if j.mimic is not None and j.mimic[0] in index:
            source = index[j.mimic[0]]
            mult, offset = j.mimic[1], j.mimic[2]
        if source is None and kind != "fixed":
            # a joint the robot model locked: draw it at its locked value
            value = locked.get(j.name, 0.0)
            origin = origin @ _motion(kind, axis, value)
            kind = "fixed"
        R = origin[:3, :3]
        out.append(
            _Joint(
                j.name,
                kind,
                tuple(quaternion_from_rotation(R)),
                origin[:3, 3].copy(),
                R.copy(),
                axis,
                source,
                mult,
                offset,
            )
        )
    return out


def _motion(kind: str, axis: np.ndarray, value: float) -> np.ndarray:
    T = np.eye(4)
    if kind == "revolute":
        from ..transforms import exp_so3

        T[:3, :3] = exp_so3(axis * value)
    else:
        T[:3, 3] = axis * value
    return T


def _locked_values(robot: Robot) -> dict[str, float]:
    """Values of the URDF joints the robot model holds fixed (e.g. the Panda's fingers)."""
    return dict(robot.locked_joints)
