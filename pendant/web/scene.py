"""The 3D scene: floor grid, base and TCP frames, the robot, the taught points, the program's
path preview coloured by sigma_min, the TCP trace, the singularity arrow and the TCP gizmo.

Every node is added with ``server.scene``: shared by all browsers and replayed to late joiners.
"""

from __future__ import annotations

import threading

import numpy as np
import viser

from ..kinematics import Robot, Singularity
from ..transforms import quaternion_from_rotation, rotation_from_quaternion
from .robot_meshes import TINT_COLORS, RobotMeshes

__all__ = ["SceneView", "sigma_colors", "PATH_COLORS"]

PATH_COLORS = {
    "ok": (30, 160, 80),
    "warning": TINT_COLORS["warning"],
    "danger": TINT_COLORS["danger"],
}
"""Colours of the path preview by sigma_min band (RGB), the same as the overlay's."""
_POINT_COLOR = (40, 110, 230)
_ARROW_COLOR = (150, 0, 255)  # the lost direction: violet, visible on the amber or red robot
_TRACE_COLOR = (20, 120, 255)
_TRACE_CHUNK = 12  # samples per trace node
_TRACE_CHUNKS = 400  # trace nodes kept (oldest removed)
_MAX_PATH_SEGMENTS = 1500


def sigma_colors(sigma: np.ndarray, warning: float, danger: float) -> np.ndarray:
    """(N, 3) uint8 colours of sigma_min values: green, amber under `warning`, red under
    `danger`."""
    out = np.empty((len(sigma), 3), dtype=np.uint8)
    out[:] = PATH_COLORS["ok"]
    out[sigma < warning] = PATH_COLORS["warning"]
    out[sigma < danger] = PATH_COLORS["danger"]
    return out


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
            axes_length=0.25 * reach,
            axes_radius=0.008 * reach,
            origin_radius=0.012 * reach,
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
            "/tcp", axes_length=0.12 * reach, axes_radius=0.005 * reach, origin_radius=0.009 * reach
        )
        self._points = scene.add_frame("/points", show_axes=False)
        self._point_nodes: list = []
        self._path = None
        self._trace_root = scene.add_frame("/trace", show_axes=False)
        self._trace_nodes: list = []
        self._trace_buffer: list[np.ndarray] = []
        self._trace_count = 0
        self._trace_lock = threading.Lock()
        self._arrow = None
        self._warning_label = None
        self.gizmo = scene.add_transform_controls(
            "/gizmo", scale=0.2 * reach, line_width=2.0, depth_test=False, opacity=0.8
        )
        self.gizmo_dragging = False
        self._lock = threading.Lock()
        server.initial_camera.position = (1.0 * reach, -0.85 * reach, 0.62 * reach)
        server.initial_camera.look_at = (0.22 * reach, 0.0, 0.25 * reach)

    # ------------------------------------------------------------ robot
    def set_robot(self, q: np.ndarray, T_base_tcp: np.ndarray) -> None:
        """Pose the robot and the TCP frame (sent to the browsers as one update)."""
        with self.server.atomic():
            self.meshes.set_q(q)
            self.tcp_frame.wxyz = quaternion_from_rotation(T_base_tcp[:3, :3])
            self.tcp_frame.position = T_base_tcp[:3, 3]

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
    def set_points(self, points: list[tuple[str, np.ndarray]]) -> None:
        """Show taught points: (name, ``T_base_tcp``) pairs, each a small frame and a label."""
        with self._lock:
            for node in self._point_nodes:
                node.remove()
            self._point_nodes = []
            s = self.reach
            for i, (name, T) in enumerate(points):
                frame = self.server.scene.add_frame(
                    f"/points/p{i}",
                    axes_length=0.06 * s,
                    axes_radius=0.003 * s,
                    origin_radius=0.012 * s,
                    origin_color=_POINT_COLOR,
                    wxyz=quaternion_from_rotation(T[:3, :3]),
                    position=T[:3, 3],
                )
                self.server.scene.add_label(
                    f"/points/p{i}/label",
                    name,
                    position=(0.0, 0.0, 0.02 * s),
                    anchor="bottom-left",
                    font_screen_scale=0.9,
                )
                self._point_nodes.append(frame)

    def set_path(
        self,
        positions: np.ndarray | None,
        sigma: np.ndarray | None,
        *,
        warning: float,
        danger: float,
    ) -> None:
        """Show the program's path (TCP positions (N, 3) [m]) coloured by sigma_min (N,);
        None hides it."""
        with self._lock:
            if self._path is not None:
                self._path.remove()
                self._path = None
            if positions is None or len(positions) < 2:
                return
            stride = max(1, int(np.ceil((len(positions) - 1) / _MAX_PATH_SEGMENTS)))
            idx = np.unique(np.r_[np.arange(0, len(positions), stride), len(positions) - 1])
            p = positions[idx]
            # colour each segment by the worst sigma_min it spans
            worst = np.minimum.reduceat(sigma, idx[:-1]) if len(idx) > 1 else sigma[idx]
            segs = np.stack([p[:-1], p[1:]], axis=1)
            keep = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) > 1e-7
            if not np.any(keep):
                return
            colors = sigma_colors(worst[: len(segs)], warning, danger)
            colors = np.repeat(colors[:, None, :], 2, axis=1)
            self._path = self.server.scene.add_line_segments(
                "/path", segs[keep], colors[keep], thickness=2.5, thickness_units="screen"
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
