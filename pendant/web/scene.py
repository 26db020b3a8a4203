"""The 3D scene: floor grid, base and TCP frames, the robot, the program's work cell (its
objects semi-transparent, the tool's shape on its frame; links and objects in collision red,
under the margin amber), the taught points (small spheres; the selected one labelled), the
program's path preview coloured by sigma_min and by clearance with arrows along it and the
current line's motion drawn bold, the TCP trace, the singularity arrow and the TCP gizmo.

Every node is added with ``server.scene``: shared by all browsers and replayed to late joiners.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

import numpy as np
import viser

from ..cell.branches import PointBranches
from ..kinematics import Robot, Singularity
from ..transforms import quaternion_from_rotation, rotation_from_quaternion
from ..workcell import CellSpec, Shape
from .robot_meshes import TINT_COLORS, GhostArm, RobotMeshes

if TYPE_CHECKING:
    import trimesh

__all__ = [
    "SceneView",
    "PointMarker",
    "sigma_bands",
    "sigma_colors",
    "path_indices",
    "shape_mesh",
    "PATH_COLORS",
    "POINT_COLORS",
    "CELL_COLOR",
    "CELL_OPACITY",
    "GHOST_COLOR",
    "GHOST_OWN_COLOR",
    "GHOST_OPACITY",
    "GHOST_PICKED_COLOR",
    "Ghost",
]

PATH_COLORS = {
    "ok": (20, 150, 60),
    "warning": TINT_COLORS["warning"],
    "danger": TINT_COLORS["danger"],
}
"""Colours of the path preview by sigma_min band (RGB), the same as the overlay's."""
POINT_COLORS = {"J": (35, 95, 215), "X": (200, 40, 150)}
"""Colours of the taught points' markers by kind: joint values (J) or a pose (X)."""
_MARKER_RADIUS = 0.009  # of the reach: 8 mm on a UR5
_CUE_COLOR = (25, 28, 35)  # the direction arrows along the path (dark: viser lightens it)
_CUE_SPACING = 0.16  # of the reach: an arrow every 15 cm of path on a UR5, one a motion at least
_CAMERA_FOV = 50.0  # [deg] viser's 75 shows the robot small
_CURRENT_COLOR = (20, 25, 35)  # the current line's motion, under the path's colours
_ARROW_COLOR = (150, 0, 255)  # the lost direction: violet, visible on the amber or red robot
_TRACE_COLOR = (20, 120, 255)
_TRACE_CHUNK = 12  # samples per trace node
_TRACE_CHUNKS = 400  # trace nodes kept (oldest removed)
_MAX_PATH_SEGMENTS = 1500
CELL_COLOR = (95, 125, 175)
"""Colour of the cell's objects (RGB) when clear; amber and red as the overlay's."""
CELL_OPACITY = 0.5
"""Opacity of the cell's objects: the robot is seen through them."""
_CELL_OPACITY_HIT = 0.6  # an object under the margin or touched: a little more visible
_TOOL_COLOR = (95, 100, 115)
_TOOL_OPACITY = 0.75
_RANK = {"ok": 0, "warning": 1, "danger": 2}
GHOST_COLOR = (222, 212, 190)
"""Colour of a ghost arm (RGB): another configuration of the selected point, a pale sand,
apart from the robot's own colours and the cell's blue."""
GHOST_OWN_COLOR = (120, 205, 150)
"""Colour of the ghost of the selected point's own configuration (a pale green, labelled
with a check mark)."""
GHOST_OPACITY = 0.28
"""Opacity of the ghost arms."""
_GHOST_OWN_OPACITY = 0.45
GHOST_PICKED_COLOR = (165, 120, 235)
"""Colour of the ghost picked in the Teach tab's list of configurations (a light violet)."""
_GHOST_PICKED_OPACITY = 0.55
_LABEL_CORNERS = ("bottom-left", "top-left", "bottom-right", "top-right")
_LABEL_ROOM = 0.15  # of the reach: labels anchored closer than this take other corners
_GHOSTS = 8  # a six-axis arm reaches a pose in at most 8 configurations


@dataclass(frozen=True)
class Ghost:
    """A ghost arm as the scene shows it."""

    configuration: str
    q: np.ndarray
    """(n,) its joint values [rad]."""
    own: bool
    """True for the point's own configuration."""
    label: str


@dataclass(frozen=True)
class PointMarker:
    """A taught point as the scene shows it."""

    name: str
    T_base_tcp: np.ndarray
    """4x4 pose of the TCP at the point [m]."""
    kind: str
    """'J' (joint values) or 'X' (a pose)."""
    line: int
    """The program line that defines it."""
    frame: str | None = None
    """The frame a pose is given in (``IN pallet``), None for the base."""


def sigma_bands(sigma: np.ndarray, warning: float, danger: float) -> np.ndarray:
    """(N,) the band of sigma_min values: 'ok', 'warning' under `warning`, 'danger' under
    `danger`."""
    out = np.full(len(sigma), "ok", dtype=object)
    out[sigma < warning] = "warning"
    out[sigma < danger] = "danger"
    return out


def sigma_colors(sigma: np.ndarray, warning: float, danger: float) -> np.ndarray:
    """(N, 3) uint8 colours of sigma_min values: green, amber under `warning`, red under
    `danger`."""
    return np.array(
        [PATH_COLORS[b] for b in sigma_bands(sigma, warning, danger)], dtype=np.uint8
    ).reshape(-1, 3)


def path_indices(n: int) -> np.ndarray:
    """The indices of the samples of an n-sample path that the preview draws (at most
    ``_MAX_PATH_SEGMENTS`` segments; the last sample always)."""
    stride = max(1, int(np.ceil((n - 1) / _MAX_PATH_SEGMENTS)))
    return np.unique(np.r_[np.arange(0, n, stride), n - 1])


def shape_mesh(shape: Shape) -> trimesh.Trimesh:
    """A triangle mesh of a cell shape [m], in the shape's own frame (a box, a cylinder along
    its z, centred; a sphere; a mesh file, scaled)."""
    import trimesh  # 0.6 s of imports (scipy, networkx): only for a cell, not at every start

    if shape.kind == "box":
        return trimesh.creation.box(extents=np.asarray(shape.size, float))
    if shape.kind == "cylinder":
        return trimesh.creation.cylinder(
            radius=float(shape.radius), height=float(shape.length), sections=40
        )
    if shape.kind == "sphere":
        return trimesh.creation.icosphere(subdivisions=3, radius=float(shape.radius))
    mesh = trimesh.load(str(shape.mesh), force="mesh")
    mesh.apply_scale(np.asarray(shape.scale, float))
    return mesh


class SceneView:
    """The pendant's scene.

    Args:
        server: The viser server.
        robot: The robot.
        geometry: 'visual' or 'collision' meshes (see :class:`RobotMeshes`).
    """

    def __init__(self, server: viser.ViserServer, robot: Robot, *, geometry: str = "visual"):
        self.server = server
        self.robot = robot
        scene = server.scene
        scene.set_up_direction("+z")
        reach = _reach(robot)
        self.reach = reach
        size = float(np.ceil(reach * 2.4 * 2) / 2)
        scene.add_grid(
            "/floor",
            width=size,
            height=size,
            cell_size=0.1,
            section_size=0.5,
            plane="xy",
            cell_color=(210, 210, 210),
            section_color=(150, 150, 150),
        )
        self.base_frame = scene.add_frame(
            "/base_frame",
            axes_length=0.15 * reach,
            axes_radius=0.005 * reach,
            origin_radius=0.008 * reach,
        )
        scene.add_label(
            "/base_frame/label",
            "base",
            position=(0.0, 0.0, -0.02),
            font_screen_scale=0.8,
            anchor="top-left",
        )
        self.meshes = RobotMeshes(server, robot, root="/robot", geometry=geometry)
        self.tcp_frame = scene.add_frame(
            "/tcp", axes_length=0.08 * reach, axes_radius=0.004 * reach, origin_radius=0.007 * reach
        )
        self._points = scene.add_frame("/points", show_axes=False)
        self._point_nodes: list = []
        self._markers: dict[str, tuple[viser.IcosphereHandle, PointMarker]] = {}
        self._click_listeners: list[Callable[[str, object], None]] = []
        self.selected: str | None = None
        """The point whose label is shown, or None."""
        self._selection_frame = scene.add_frame(
            "/selected_point",
            axes_length=0.05 * reach,
            axes_radius=0.0025 * reach,
            origin_radius=0.0,
            visible=False,
        )
        self.point_label = scene.add_label(
            "/selected_point_label",
            "",
            anchor="bottom-left",
            font_screen_scale=0.95,
            visible=False,
        )
        """The one label of a taught point: the selected point's."""
        self._ghost_arms: list[GhostArm] = []  # made at the first selection, then reused
        self._ghost_labels: list[viser.LabelHandle] = []
        self.ghosts: tuple[Ghost, ...] = ()
        self._picked: str | None = None
        """The ghost arms shown (the selected point's configurations), in slot order."""
        self._ghost_listeners: list[Callable[[str, object], None]] = []
        self.path_bands: dict[str, viser.LineSegmentsHandle] = {}
        """The path's segments by sigma_min band ('ok', 'warning', 'danger')."""
        self._cues = None
        self._current = None
        self._current_line: int | None = None
        self._seg_points: np.ndarray | None = None  # (M, 2, 3) the path's drawn segments
        self._seg_lines: np.ndarray | None = None  # (M,) their program lines
        self._trace_root = scene.add_frame("/trace", show_axes=False)
        self._trace_nodes: list = []
        self._trace_buffer: list[np.ndarray] = []
        self._trace_count = 0
        self._trace_lock = threading.Lock()
        self._arrow = None
        self._warning_label = None
        self._cell_root = scene.add_frame("/cell", show_axes=False)
        self._cell_nodes: list = []
        self.cell_objects: dict[str, viser.MeshHandle] = {}
        """The cell's objects in the scene, by name."""
        self.cell_tool: viser.MeshHandle | None = None
        """The tool's shape (riding on its frame), or None."""
        self._tool_frame: str | None = None
        self._T_frame_tool = np.eye(4)
        self._cell_levels: dict[str, str] = {}
        self._q: np.ndarray | None = None
        self.gizmo = scene.add_transform_controls(
            "/gizmo", scale=0.14 * reach, line_width=2.0, depth_test=False, opacity=0.8
        )
        self.gizmo_dragging = False
        self._lock = threading.Lock()
        # the robot's frames at home: what the camera must show besides the taught points
        self._robot_extent = np.array(
            [robot.frame_pose(robot.home, f)[:3, 3] for f in robot.frame_names] + [[0.0, 0.0, 0.0]]
        )
        server.initial_camera.fov = np.radians(_CAMERA_FOV)
        self._frame_camera(np.zeros((0, 3)))

    # ------------------------------------------------------------ robot
    def set_robot(self, q: np.ndarray, T_base_tcp: np.ndarray) -> None:
        """Pose the robot and the TCP frame (sent to the browsers as one update)."""
        self._q = np.array(q, dtype=float)
        with self._lock, self.server.atomic():
            self.meshes.set_q(q)
            self.tcp_frame.wxyz = quaternion_from_rotation(T_base_tcp[:3, :3])
            self.tcp_frame.position = T_base_tcp[:3, 3]
            self._pose_tool()

    # ------------------------------------------------------------ cell
    def set_cell(self, cell: CellSpec | None) -> None:
        """Draw the work cell (None: none): each object semi-transparent where the cell
        file places it (the robot's base frame), and the tool's shape on its frame. A mesh
        file that cannot be read is left out (the check reports the cell's problems)."""
        with self._lock:
            for node in self._cell_nodes:
                node.remove()
            self._cell_nodes = []
            self.cell_objects = {}
            self.cell_tool = None
            self._tool_frame = None
            self._cell_levels = {}
            self.meshes.set_link_tints({})
            if cell is None:
                return
            scene = self.server.scene
            for i, obj in enumerate(cell.objects):
                mesh = _mesh_or_none(obj.shape)
                if mesh is None:
                    continue
                T = np.asarray(obj.pose, float)
                handle = scene.add_mesh_simple(
                    f"/cell/object{i}",
                    np.asarray(mesh.vertices, dtype=np.float32),
                    np.asarray(mesh.faces, dtype=np.uint32),
                    color=CELL_COLOR,
                    opacity=CELL_OPACITY,
                    flat_shading=obj.shape.kind == "box",
                    cast_shadow=False,
                    receive_shadow=False,
                    wxyz=quaternion_from_rotation(T[:3, :3]),
                    position=T[:3, 3],
                )
                self._cell_nodes.append(handle)
                self.cell_objects[obj.name] = handle
            if cell.tool is not None and cell.tool.frame in self.robot.frame_names:
                mesh = _mesh_or_none(cell.tool.shape)
                if mesh is not None:
                    self._tool_frame = cell.tool.frame
                    self._T_frame_tool = np.asarray(cell.tool.pose, float)
                    self.cell_tool = scene.add_mesh_simple(
                        "/cell_tool",
                        np.asarray(mesh.vertices, dtype=np.float32),
                        np.asarray(mesh.faces, dtype=np.uint32),
                        color=_TOOL_COLOR,
                        opacity=_TOOL_OPACITY,
                        cast_shadow=False,
                        receive_shadow=False,
                    )
                    self._cell_nodes.append(self.cell_tool)
                    self._pose_tool()

    def tool_shape_pose(self) -> np.ndarray | None:
        """4x4 T_base_shape [m] of the tool's shape now, or None without one."""
        if self._tool_frame is None or self._q is None:
            return None
        return self.robot.frame_pose(self._q, self._tool_frame) @ self._T_frame_tool

    def _pose_tool(self) -> None:
        T = self.tool_shape_pose()
        if T is None or self.cell_tool is None:
            return
        self.cell_tool.wxyz = quaternion_from_rotation(T[:3, :3])
        self.cell_tool.position = T[:3, 3]

    def set_clearance(self, levels: Mapping[str, str]) -> None:
        """Colour what is in collision red and what is under the margin amber: the links
        (the robot's meshes), the tool's shape and the cell's objects, by name ('warning' or
        'danger'); the others take their own colours again."""
        with self._lock:
            if levels == self._cell_levels:
                return
            self._cell_levels = dict(levels)
            with self.server.atomic():
                for name, handle in self.cell_objects.items():
                    level = levels.get(name)
                    color = CELL_COLOR if level is None else TINT_COLORS[level]
                    opacity = CELL_OPACITY if level is None else _CELL_OPACITY_HIT
                    if tuple(handle.color) != tuple(color):
                        handle.color = color
                    if handle.opacity != opacity:
                        handle.opacity = opacity
                if self.cell_tool is not None:
                    level = levels.get("tool")
                    color = _TOOL_COLOR if level is None else TINT_COLORS[level]
                    if tuple(self.cell_tool.color) != tuple(color):
                        self.cell_tool.color = color
                self.meshes.set_link_tints(
                    {k: v for k, v in levels.items() if k not in self.cell_objects}
                )

    def cell_color(self, name: str) -> tuple[int, int, int] | None:
        """The colour an object (or ``tool``) of the cell is drawn with now, or None."""
        handle = self.cell_tool if name == "tool" else self.cell_objects.get(name)
        return None if handle is None else tuple(int(v) for v in handle.color)

    def set_gizmo(self, T_base_tcp: np.ndarray) -> None:
        """Put the gizmo on the TCP (unless an operator is dragging it)."""
        if self.gizmo_dragging:
            return
        self.gizmo.wxyz = quaternion_from_rotation(T_base_tcp[:3, :3])
        self.gizmo.position = T_base_tcp[:3, 3]

    def gizmo_pose(self) -> np.ndarray:
        """The gizmo's pose as a 4x4 ``T_base_tcp`` [m]."""
        T = np.eye(4)
        T[:3, :3] = rotation_from_quaternion(np.asarray(self.gizmo.wxyz, dtype=float))
        T[:3, 3] = np.asarray(self.gizmo.position, dtype=float)
        return T

    # ------------------------------------------------------------ points and path
    def set_points(self, points: Sequence[PointMarker]) -> None:
        """Show taught points, each a small sphere coloured by its kind (J or X). No label
        is shown but the selected point's (:meth:`select_point`): labels of nearby points
        never pile up. The selection survives when its point is still there."""
        with self._lock:
            for node in self._point_nodes:
                node.remove()
            self._point_nodes = []
            self._markers = {}
            s = self.reach
            for i, point in enumerate(points):
                T = point.T_base_tcp
                marker = self.server.scene.add_icosphere(
                    f"/points/p{i}",
                    radius=_MARKER_RADIUS * s,
                    color=POINT_COLORS.get(point.kind, POINT_COLORS["J"]),
                    subdivisions=2,
                    cast_shadow=False,
                    receive_shadow=False,
                    position=T[:3, 3],
                )
                marker.on_click(partial(self._clicked, point.name))
                self._point_nodes.append(marker)
                self._markers[point.name] = (marker, point)
            self._show_selection()
            self._frame_camera(np.array([p.T_base_tcp[:3, 3] for p in points]).reshape(-1, 3))

    def _frame_camera(self, positions: np.ndarray) -> None:
        """Aim the camera a browser starts with (and 'Reset view' returns to) at the robot
        at home and the taught points (those (N, 3) [m]), from the front right and above;
        browsers already looking keep their view."""
        r = self.reach
        pts = np.vstack([positions, self._robot_extent])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        size = max(float(np.linalg.norm(hi - lo)), 0.5 * r)
        distance = 1.4 * 0.5 * size / np.tan(np.radians(_CAMERA_FOV) / 2)
        look_at = (lo + hi) / 2
        direction = np.array([0.8, -0.9, 0.55])
        direction /= np.linalg.norm(direction)
        self.server.initial_camera.look_at = tuple(look_at)
        self.server.initial_camera.position = tuple(look_at + distance * direction)

    def on_point_click(self, callback: Callable[[str, object], None]) -> None:
        """Call ``callback(name, client)`` when a browser clicks a point's marker (on
        viser's thread pool)."""
        self._click_listeners.append(callback)

    def _clicked(self, name: str, event) -> None:
        for cb in list(self._click_listeners):
            cb(name, event.client)

    def select_point(self, name: str | None) -> None:
        """Show the label and the orientation of point `name` (None: of no point)."""
        with self._lock:
            self.selected = name
            self._show_selection()

    def _show_selection(self) -> None:
        entry = self._markers.get(self.selected) if self.selected is not None else None
        for marker, point in self._markers.values():
            radius = _MARKER_RADIUS * self.reach * (1.6 if point.name == self.selected else 1.0)
            if marker.radius != radius:
                marker.radius = radius
        if entry is None:
            if self.point_label.visible:
                self.point_label.visible = False
                self._selection_frame.visible = False
            return
        point = entry[1]
        T = point.T_base_tcp
        kind = point.kind if point.frame is None else f"{point.kind} in {point.frame}"
        text = f"{point.name}  ·  {kind}  ·  line {point.line}"
        with self.server.atomic():
            self._selection_frame.wxyz = quaternion_from_rotation(T[:3, :3])
            self._selection_frame.position = T[:3, 3]
            self._selection_frame.visible = True
            self.point_label.text = text
            self.point_label.position = T[:3, 3] + np.array([0.0, 0.0, 0.03 * self.reach])
            self.point_label.visible = True

    # ------------------------------------------------------------ ghost arms
    def show_branches(self, branches: PointBranches | None) -> None:
        """Show the selected point's other configurations as translucent ghost arms, each
        labelled with its configuration, and its own configuration's arm (pale green, its
        label marked ✓); None hides them. The ghosts are made once and then re-posed, shown and
        hidden."""
        with self._lock:
            shown: list[Ghost] = []
            if branches is not None:
                if branches.q_own is not None:
                    mark = f"✓ {branches.own} · {branches.name}"
                    if not branches.stated:
                        mark += " (no config=: solved from the arm now)"
                    shown.append(Ghost(branches.own, branches.q_own, True, mark))
                for b in branches.others[: _GHOSTS - len(shown)]:
                    shown.append(Ghost(b.configuration, b.q, False, b.configuration))
            if shown and not self._ghost_arms:
                self._make_ghosts()
            anchors = [self._label_anchor(g.q) for g in shown]
            with self.server.atomic():
                placed: list[tuple[np.ndarray, str]] = []
                for i, arm in enumerate(self._ghost_arms):
                    label = self._ghost_labels[i]
                    if i >= len(shown):
                        arm.visible = False
                        if label.visible:
                            label.visible = False
                        continue
                    g = shown[i]
                    arm.set_q(g.q)
                    arm.visible = True
                    # labels whose elbows are close (a wrist flip apart, or mirrored
                    # branches): each takes another corner of its anchor point
                    near = {
                        a
                        for p, a in placed
                        if np.linalg.norm(p - anchors[i]) < _LABEL_ROOM * self.reach
                    }
                    anchor = next((a for a in _LABEL_CORNERS if a not in near), _LABEL_CORNERS[0])
                    placed.append((anchors[i], anchor))
                    if label.anchor != anchor:
                        label.anchor = anchor
                    label.position = anchors[i]
                    label.visible = True
                self.ghosts = tuple(shown)
                self._paint_ghosts()

    def pick_ghost(self, configuration: str | None) -> None:
        """Draw the ghost of `configuration` (one the Teach tab's list has picked) stronger,
        in violet, so that the operator sees which arm it is before using it."""
        with self._lock:
            self._picked = configuration
            with self.server.atomic():
                self._paint_ghosts()

    def _paint_ghosts(self) -> None:
        for g, arm, label in zip(self.ghosts, self._ghost_arms, self._ghost_labels, strict=False):
            picked = not g.own and g.configuration == self._picked
            if g.own:
                color, opacity, text = GHOST_OWN_COLOR, _GHOST_OWN_OPACITY, g.label
            elif picked:
                color, opacity, text = GHOST_PICKED_COLOR, _GHOST_PICKED_OPACITY, f"▸ {g.label}"
            else:
                color, opacity, text = GHOST_COLOR, GHOST_OPACITY, g.label
            arm.set_color(color)
            for m in arm.meshes:
                if m.opacity != opacity:
                    m.opacity = opacity
            if label.text != text:
                label.text = text

    def _make_ghosts(self) -> None:
        for i in range(_GHOSTS):
            arm = self.meshes.ghost(f"/ghost{i}", color=GHOST_COLOR, opacity=GHOST_OPACITY)
            for m in arm.meshes:
                m.on_click(partial(self._ghost_clicked, i))
            self._ghost_arms.append(arm)
            self._ghost_labels.append(
                self.server.scene.add_label(
                    f"/ghost_label{i}",
                    "",
                    anchor="bottom-left",
                    font_screen_scale=0.8,
                    visible=False,
                )
            )

    def _label_anchor(self, q: np.ndarray) -> np.ndarray:
        """Where a ghost's label goes: at its elbow (the joint origin farthest from the
        line from the base to the TCP), where the configurations differ most."""
        points = self.robot.joint_axes(q)[1]
        a, b = np.zeros(3), self.robot.fk(q)[:3, 3]
        d = b - a
        n = float(d @ d)
        t = np.clip((points - a) @ d / n, 0.0, 1.0) if n > 0 else np.zeros(len(points))
        far = np.linalg.norm(points - (a + t[:, None] * d), axis=1)
        return points[int(np.argmax(far))]

    def ghost_arm(self, configuration: str) -> GhostArm | None:
        """The ghost arm shown for `configuration`, or None (tests)."""
        for g, arm in zip(self.ghosts, self._ghost_arms, strict=False):
            if g.configuration == configuration:
                return arm
        return None

    def on_ghost_click(self, callback: Callable[[str, object], None]) -> None:
        """Call ``callback(configuration, client)`` when a browser clicks a ghost arm (on
        viser's thread pool; the point's own configuration's too)."""
        self._ghost_listeners.append(callback)

    def _ghost_clicked(self, slot: int, event) -> None:
        ghosts = self.ghosts
        if slot >= len(ghosts):
            return  # hidden meanwhile
        for cb in list(self._ghost_listeners):
            cb(ghosts[slot].configuration, event.client)

    def set_path(
        self,
        positions: np.ndarray | None,
        sigma: np.ndarray | None,
        *,
        warning: float,
        danger: float,
        lines: np.ndarray | None = None,
        clearance: np.ndarray | None = None,
    ) -> None:
        """Show the program's path (TCP positions (N, 3) [m]) coloured by sigma_min (N,),
        with small arrows along it in the direction of travel; None hides it.

        Args:
            lines: (N,) the program line of each sample: each motion gets its own arrows,
                and :meth:`highlight_line` draws one line's motion bold.
            clearance: (N,) the clearance level of each sample ('ok', 'warning' under the
                cell's margin, 'danger' in collision; at least those of
                :func:`path_indices`): a segment takes the worse of its sigma_min band and
                its clearance.
        """
        with self._lock:
            for node in [*self.path_bands.values(), self._cues]:
                if node is not None:
                    node.remove()
            self._cues = None
            self.path_bands = {}
            self._seg_points = None
            self._seg_lines = None
            if positions is None or len(positions) < 2:
                self._show_current()
                return
            if lines is None:
                lines = np.zeros(len(positions), dtype=int)
            idx = path_indices(len(positions))
            p = positions[idx]
            # colour each segment by the worst sigma_min it spans
            worst = np.minimum.reduceat(sigma, idx[:-1]) if len(idx) > 1 else sigma[idx]
            segs = np.stack([p[:-1], p[1:]], axis=1)
            keep = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) > 1e-7
            if not np.any(keep):
                self._show_current()
                return
            # one node per band, each of one colour: viser takes per-vertex colours of lines
            # as linear RGB (they show washed out) but converts a node's colour from sRGB
            bands = sigma_bands(worst[: len(segs)], warning, danger)
            if clearance is not None and len(idx) > 1:
                rank = np.array([_RANK[v] for v in clearance])
                near = np.maximum(np.maximum.reduceat(rank, idx[:-1]), rank[idx[1:]])
                names = np.array(list(_RANK), dtype=object)
                worse = near > np.array([_RANK[b] for b in bands])
                bands = np.where(worse, names[near], bands)
            for band, color in PATH_COLORS.items():
                mine = keep & (bands == band)
                if np.any(mine):
                    self.path_bands[band] = self.server.scene.add_line_segments(
                        f"/path_{band}", segs[mine], color, thickness=4.0, thickness_units="screen"
                    )
            # a segment belongs to the motion that arrives at its end
            self._seg_points = segs[keep]
            self._seg_lines = np.asarray(lines)[idx[1:]][keep]
            cues = _direction_cues(self._seg_points, self._seg_lines, self.reach)
            if len(cues):
                s = self.reach
                self._cues = self.server.scene.add_arrows(
                    "/path_arrows",
                    cues,
                    _CUE_COLOR,
                    shaft_radius=0.0025 * s,
                    head_radius=0.009 * s,
                    head_length=0.022 * s,
                )
            self._show_current()

    def highlight_line(self, line: int | None) -> None:
        """Draw the motion of program line `line` bold on the path (None: none)."""
        with self._lock:
            if line == self._current_line:
                return
            self._current_line = line
            self._show_current()

    def _show_current(self) -> None:
        if self._current is not None:
            self._current.remove()
            self._current = None
        if self._current_line is None or self._seg_points is None:
            return
        mine = self._seg_lines == self._current_line
        if not np.any(mine):
            return
        self._current = self.server.scene.add_line_segments(
            "/path_current",
            self._seg_points[mine],
            _CURRENT_COLOR,
            thickness=7.0,
            thickness_units="screen",
        )

    # ------------------------------------------------------------ trace
    def trace_add(self, p: np.ndarray) -> None:
        """Append a TCP position [m] to the trace."""
        with self._trace_lock:
            buf = self._trace_buffer
            if buf and float(np.linalg.norm(buf[-1] - p)) < 5e-4:
                return
            buf.append(np.array(p, dtype=float))
            if len(buf) > _TRACE_CHUNK:
                self._flush_trace()

    def trace_flush(self) -> None:
        with self._trace_lock:
            if len(self._trace_buffer) > 1:
                self._flush_trace()

    def _flush_trace(self) -> None:
        pts = np.array(self._trace_buffer)
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        self._trace_count += 1
        node = self.server.scene.add_line_segments(
            f"/trace/c{self._trace_count}",
            segs,
            _TRACE_COLOR,
            thickness=4.5,
            thickness_units="screen",
        )
        self._trace_nodes.append(node)
        if len(self._trace_nodes) > _TRACE_CHUNKS:
            self._trace_nodes.pop(0).remove()
        self._trace_buffer = [self._trace_buffer[-1]]

    def trace_clear(self) -> None:
        with self._trace_lock:
            for node in self._trace_nodes:
                node.remove()
            self._trace_nodes = []
            self._trace_buffer = []

    # ------------------------------------------------------------ singularity
    def set_singularity(self, severity: str, sing: Singularity, T_base_tcp: np.ndarray) -> None:
        """Show (or hide, for 'ok') the singularity overlay: the robot tinted, an arrow along
        the Cartesian direction the TCP cannot move in, and a warning label at the TCP."""
        with self._lock:
            self.meshes.set_tint(None if severity == "ok" else severity)
        if severity == "ok":
            if self._arrow is not None:
                self._arrow.visible = False
                self._warning_label.visible = False
            return
        color = _ARROW_COLOR
        p = T_base_tcp[:3, 3]
        lost = np.asarray(sing.lost_direction, dtype=float)
        lin, ang = lost[:3], lost[3:]
        d = lin if np.linalg.norm(lin) >= np.linalg.norm(ang) else ang
        n = float(np.linalg.norm(d))
        d = d / n if n > 1e-9 else np.array([0.0, 0.0, 1.0])
        length = 0.3 * self.reach
        pts = np.array([[p, p + d * length], [p, p - d * length]], dtype=np.float32)
        text = (
            f"{sing.kind.upper()} SINGULARITY  σmin {sing.sigma_min:.3f}"
            if sing.kind in ("wrist", "elbow", "shoulder")
            else f"SINGULARITY {sing.kind}  σmin {sing.sigma_min:.3f}"
        )
        s = self.reach
        if self._arrow is None:
            self._arrow = self.server.scene.add_arrows(
                "/singularity/arrow",
                pts,
                color,
                shaft_radius=0.006 * s,
                head_radius=0.018 * s,
                head_length=0.05 * s,
            )
            self._warning_label = self.server.scene.add_label(
                "/singularity/label",
                text,
                position=p + d * length,
                anchor="bottom-center",
                font_screen_scale=1.2,
            )
        else:
            self._arrow.points = pts
            self._arrow.colors = np.asarray(color, dtype=np.uint8)
            self._arrow.visible = True
            self._warning_label.text = text
            self._warning_label.position = p + d * length
            self._warning_label.visible = True


def _mesh_or_none(shape: Shape) -> trimesh.Trimesh | None:
    try:
        return shape_mesh(shape)
    except Exception:  # noqa: BLE001  (an unreadable mesh file: the check says so)
        return None


def _direction_cues(segs: np.ndarray, lines: np.ndarray, reach: float) -> np.ndarray:
    """(K, 2, 3) short arrows along a path of segments (M, 2, 3) [m]: for each motion (a run
    of segments of one program line) of some length, one arrow every ``_CUE_SPACING * reach``
    of path and at least one, centred on the path and pointing the way it is travelled."""
    length = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
    arrow = 0.04 * reach
    out = []
    bounds = np.flatnonzero(np.diff(lines)) + 1
    for run in np.split(np.arange(len(segs)), bounds):
        total = float(length[run].sum())
        if total < 1.5 * arrow:
            continue
        count = max(1, int(total / (_CUE_SPACING * reach)))
        ends = np.cumsum(length[run])
        for at in (np.arange(count) + 0.5) * total / count:
            k = run[min(int(np.searchsorted(ends, at)), len(run) - 1)]
            a, b = segs[k]
            d = (b - a) / length[k]
            before = ends[k - run[0]] - length[k]
            c = a + d * (at - before)
            out.append([c - 0.5 * arrow * d, c + 0.5 * arrow * d])
    return np.asarray(out, dtype=np.float32).reshape(-1, 2, 3)


def _reach(robot: Robot) -> float:
    """A length scale for the scene: the largest TCP distance from the base over a few
    configurations [m] (at least 0.3)."""
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -np.pi)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, np.pi)
    r = float(np.linalg.norm(robot.fk(robot.home)[:3, 3]))
    for _ in range(24):
        r = max(r, float(np.linalg.norm(robot.fk(rng.uniform(lo, hi))[:3, 3])))
    return max(r, 0.3)
