"""The robot model: forward kinematics, Jacobian, singularity measures, inverse velocity,
resolved-motion-rate control and inverse kinematics, on Pinocchio.

Everything is SI: joint values [rad] (revolute) or [m] (prismatic), poses as 4x4 homogeneous
``T_base_tcp`` arrays [m], twists as (vx, vy, vz, wx, wy, wz) [m/s, rad/s] in the base frame.
Pinocchio types never leave this module.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import closed_form
from .catalog import RobotSpec, resolve_package_uri, resolve_robot
from .errors import InvalidInputError, RobotLoadError, UnknownFrameError, UnreachableError
from .urdf import read_urdf

__all__ = ["Robot", "Singularity", "IkPathResult", "IK_TOLERANCE"]

IK_TOLERANCE = 1e-9
"""Newton iterations stop when the pose error (the norm of log6 of the error transform, m and
rad together; the position alone below six axes) is under this. Solutions are accepted within
1e-6 m and 1e-6 rad."""

_TCP_FRAME = "pendant_tcp"
_SIX_AXIS_KINDS = ("wrist", "elbow", "shoulder")
_ROW_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
_EYE3 = np.eye(3)
_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI


@dataclass(frozen=True)
class IkPathResult:
    """Inverse kinematics along a sampled path (see :meth:`Robot.ik_path`)."""

    q: np.ndarray
    """(K, n) joint values of the samples solved, K = N when all were."""
    failed_at: int | None = None
    """Index of the first sample without a solution, or None."""
    reason: str = ""
    """'unreachable' or 'joint-limit' when failed_at is set."""
    joint: int | None = None
    """Index of the joint whose limit the path leaves ('joint-limit')."""
    residual: float = 0.0
    """Position error of the best attempt at the failing sample [m]."""


@dataclass(frozen=True)
class Singularity:
    """How close a configuration is to a singular one (det J = 0), over the task directions.

    The singular values are those of the task Jacobian (the rows of J the robot can control:
    all six for six or more axes, the position rows it moves for fewer), linear rows in [m/s]
    and angular rows in [rad/s] per unit joint rate.
    """

    sigma_min: float
    """Smallest singular value of the task Jacobian; 0 at a singularity."""
    manipulability: float
    """Yoshikawa's measure sqrt(det(J J^T)), the product of the singular values (|det J| when
    J is square)."""
    condition: float
    """sigma_max / sigma_min (inf at a singularity)."""
    kind: str
    """Six-axis arms: 'wrist', 'elbow' or 'shoulder' (the nearest of the three classic
    singularities). Other robots: the Cartesian direction that is lost, e.g.
    'linear (+1.00, +0.00, +0.00)'."""
    lost_direction: np.ndarray
    """(6,) unit twist direction (vx vy vz wx wy wz) in the base frame in which the TCP can
    move least: the left singular vector of sigma_min, zero in uncontrolled rows."""
    singular_values: np.ndarray
    """(m,) all singular values, largest first."""
    measures: dict[str, float] = field(default_factory=dict)
    """Six-axis arms: the geometric distance to each classic singularity (0 = singular):
    'wrist' = sin of the angle between axes 4 and 6, 'elbow' = sin of the angle between the
    upper arm and the shoulder-to-wrist line, 'shoulder' = distance of the wrist point from the
    plane of axes 1 and 2 over the arm's reach."""


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


class Robot:
    """A fixed-base serial robot with a TCP frame.

    Build it with :meth:`Robot.load`. Methods are safe to call from several threads (each
    call holds the robot's lock around Pinocchio's shared data).
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str,
        urdf_path: Path | None,
        tcp_frame: str,
        tool: np.ndarray | None,
        acceleration_limits: np.ndarray,
        home: np.ndarray | None,
        joint_kinds: Sequence[str],
        mesh_uris: Sequence[str] = (),
        locked_joints: dict[str, float] | None = None,
        description: str = "",
    ):
        self._model = model
        self._data = None  # created once the TCP frame is added (createData is O(n^2) in pin)
        self._lock = threading.RLock()
        self.name = name
        """Robot name."""
        self.description = description
        self.urdf_path = urdf_path
        """The URDF the model was built from, or None."""
        self.mesh_uris = tuple(mesh_uris)
        self.locked_joints = dict(locked_joints or {})
        """URDF joints held fixed (not in the joint vector), name -> value [rad or m]."""
        self._joint_kinds = tuple(joint_kinds)
        self._lower = _readonly(model.lowerPositionLimit)
        self._upper = _readonly(model.upperPositionLimit)
        self._velocity = _readonly(model.velocityLimit)
        self._acceleration = _readonly(acceleration_limits)
        self._revolute = np.array([k == "revolute" for k in joint_kinds])
        self._frame_names = tuple(f.name for f in model.frames if f.name != _TCP_FRAME)
        self._tcp_parent_frame = tcp_frame
        self._set_tcp(tcp_frame, tool)
        self._default_tcp = (tcp_frame, None if tool is None else np.array(tool, dtype=float))
        self._task_rows = self._find_task_rows()
        self._full_pose = len(self._task_rows) == 6
        self._home = _readonly(home if home is not None else self.clip(np.zeros(self.dof)))
        self._industrial_6r = self._is_industrial_6r()
        self._w_seed = 1.0 / self._velocity  # seed distance: time-like, per axis speed
        # limits with the tolerance used when shifting revolute joints by whole turns;
        # prismatic joints cannot be shifted: their window is narrower than a turn anyway
        self._lower_tol = self._lower - 1e-9
        self._upper_tol = self._upper + 1e-9
        self._lower_list = self._lower_tol.tolist()
        self._upper_list = self._upper_tol.tolist()
        self._w_list = self._w_seed.tolist()
        self._lo_exact = self._lower.tolist()
        self._hi_exact = self._upper.tolist()

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(
        cls,
        spec: str | Path,
        *,
        tcp_frame: str | None = None,
        tool: np.ndarray | None = None,
    ) -> Robot:
        """Load a robot by name (``robots/``, e.g. ``"ur5"``, ``"irb120"``, ``"rr_planar"``),
        by the path of a folder with a ``robot.toml``, or by the path of a URDF file.

        Args:
            spec: The robot name or path.
            tcp_frame: Frame to use as the TCP (default: the robot's own, else ``tool0``, else
                the last link).
            tool: Optional 4x4 tool offset ``T_frame_tcp`` [m] from that frame to the TCP.

        Raises:
            RobotLoadError: unknown name (listing the available ones), missing or malformed
                URDF (naming the file and the problem).
            UnknownFrameError: `tcp_frame` is not a frame of the model.
        """
        rs = resolve_robot(spec)
        return cls._from_spec(rs, tcp_frame=tcp_frame, tool=tool)

    @classmethod
    def _from_spec(cls, rs: RobotSpec, *, tcp_frame, tool) -> Robot:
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
        joint_kinds = [kinds[n] for n in names]
        acc = np.array(
            [
                rs.acceleration_limits.get(n, rs.acceleration_limits.get("default", 10.0))
                for n in names
            ]
        )
        if np.any(acc <= 0):
            raise RobotLoadError(f"{rs.name}: acceleration limits must be positive", spec=rs.name)
        home = None
        if rs.home_deg_mm is not None:
            if len(rs.home_deg_mm) != len(names):
                raise RobotLoadError(
                    f"{rs.name}: 'home' has {len(rs.home_deg_mm)} values, the robot has "
                    f"{len(names)} joints",
                    spec=rs.name,
                )
            home = np.array(
                [
                    math.radians(v) if k == "revolute" else v / 1000.0
                    for v, k in zip(rs.home_deg_mm, joint_kinds, strict=True)
                ]
            )
        frame = tcp_frame or rs.tcp_frame
        if frame is None:
            frame = (
                "tool0" if model.existFrame("tool0") else model.frames[len(model.frames) - 1].name
            )
        return cls(
            model,
            name=rs.name,
            urdf_path=rs.urdf_path,
            tcp_frame=frame,
            tool=tool,
            acceleration_limits=acc,
            home=home,
            joint_kinds=joint_kinds,
            mesh_uris=info.mesh_uris,
            locked_joints=locked,
            description=rs.description,
        )

    def _set_tcp(self, frame: str, tool: np.ndarray | None) -> None:
        model = self._model
        if frame not in self._frame_names:
            raise UnknownFrameError(frame, self._frame_names)
        T_frame_tcp = np.eye(4) if tool is None else self._check_transform(tool, "tool")
        parent_id = model.getFrameId(frame)
        parent = model.frames[parent_id]
        placement = parent.placement * pin.SE3(T_frame_tcp[:3, :3], T_frame_tcp[:3, 3])
        if model.existFrame(_TCP_FRAME):
            fid = model.getFrameId(_TCP_FRAME)
            model.frames[fid].placement = placement
            model.frames[fid].parentJoint = parent.parentJoint
        else:
            model.addFrame(
                pin.Frame(
                    _TCP_FRAME, parent.parentJoint, parent_id, placement, pin.FrameType.OP_FRAME
                )
            )
            self._data = model.createData()
        self._fid = model.getFrameId(_TCP_FRAME)
        self._tcp_parent_frame = frame
        self._tool = _readonly(T_frame_tcp)
        self._closed_form = closed_form.recognise(model, self._fid)
        self._curvature_bound = self._second_derivative_bound()

    def reset_tcp(self) -> None:
        """Back to the TCP the robot was loaded with (frame and tool offset)."""
        frame, tool = self._default_tcp
        with self._lock:
            if frame == self._tcp_parent_frame and np.array_equal(
                self._tool, np.eye(4) if tool is None else tool
            ):
                return  # already there: keep the closed form recognised for it
            self._set_tcp(frame, tool)

    def set_tcp(self, frame: str | None = None, *, tool: np.ndarray | None = None) -> None:
        """Select the TCP: a frame of the model (default: keep the current one) and an optional
        4x4 tool offset from it [m].

        Raises:
            UnknownFrameError: `frame` is not a frame of the model.
        """
        frame = frame or self._tcp_parent_frame
        with self._lock:
            if frame == self._tcp_parent_frame and np.array_equal(
                self._tool, np.eye(4) if tool is None else np.asarray(tool, dtype=float)
            ):
                return  # unchanged: keep the closed form recognised for it
            self._set_tcp(frame, tool)

    # ------------------------------------------------------------------ properties
    @property
    def dof(self) -> int:
        """Number of joints moved by the robot."""
        return self._model.nq

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names as in the URDF, in the order of every joint vector."""
        return tuple(self._model.names)[1:]

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """'revolute' or 'prismatic' per joint."""
        return self._joint_kinds

    @property
    def revolute(self) -> np.ndarray:
        """(n,) bool: True for revolute joints (values in rad), False for prismatic (m)."""
        return self._revolute

    @property
    def lower_limits(self) -> np.ndarray:
        """(n,) lower position limits [rad or m], read-only."""
        return self._lower

    @property
    def upper_limits(self) -> np.ndarray:
        """(n,) upper position limits [rad or m], read-only."""
        return self._upper

    @property
    def velocity_limits(self) -> np.ndarray:
        """(n,) velocity limits [rad/s or m/s], read-only."""
        return self._velocity

    @property
    def acceleration_limits(self) -> np.ndarray:
        """(n,) acceleration limits [rad/s^2 or m/s^2], read-only."""
        return self._acceleration

    @property
    def home(self) -> np.ndarray:
        """(n,) home configuration [rad or m], read-only."""
        return self._home

    @property
    def tcp_frame(self) -> str:
        """Name of the frame the TCP is attached to."""
        return self._tcp_parent_frame

    @property
    def tool(self) -> np.ndarray:
        """4x4 tool offset ``T_frame_tcp`` from :attr:`tcp_frame` to the TCP [m], read-only."""
        return self._tool

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Every frame of the model (links, joints, fixed frames)."""
        return self._frame_names

    @property
    def task_rows(self) -> tuple[int, ...]:
        """Rows of the 6-row Jacobian (vx vy vz wx wy wz) that the robot controls: all six for
        arms of six or more axes; the position rows it can move for fewer axes."""
        return self._task_rows

    @property
    def full_pose(self) -> bool:
        """True when inverse kinematics solves position and orientation (6 task rows)."""
        return self._full_pose

    @property
    def curvature_bound(self) -> float:
        """M [m]: an upper bound of every |d2 p / dq_i dq_j| of the TCP position p, for any q.

        For revolute joints these are cross products with a lever arm no longer than the
        largest distance from a joint origin to the TCP, itself at most the sum of the link
        lengths (plus prismatic strokes); for prismatic pairs at most 1. Recomputed with the
        TCP."""
        return self._curvature_bound

    def _second_derivative_bound(self) -> float:
        model = self._model
        reach = sum(
            float(np.linalg.norm(model.jointPlacements[j].translation))
            for j in range(2, model.njoints)
        )
        reach += float(np.linalg.norm(model.frames[self._fid].placement.translation))
        strokes = np.where(self._revolute, 0.0, np.abs(self._upper) + np.abs(self._lower))
        return max(reach + float(np.sum(strokes)), 1.0)

    @property
    def closed_form_family(self) -> str | None:
        """Name of the closed-form IK family recognised for this arm, or None (numerical IK)."""
        return None if self._closed_form is None else self._closed_form.family

    def mesh_paths(self) -> list[Path]:
        """Files the URDF's visual meshes resolve to (some may be missing)."""
        if self.urdf_path is None:
            return []
        return [resolve_package_uri(u, self.urdf_path) for u in self.mesh_uris]

    def check_meshes(self) -> None:
        """Raise if a visual mesh of the URDF cannot be found (the kinematics do not need
        them; drawing the robot does).

        Raises:
            RobotLoadError: naming the URDF, the mesh URIs and where they were looked for.
        """
        missing = [
            (uri, path)
            for uri, path in zip(self.mesh_uris, self.mesh_paths(), strict=True)
            if not path.is_file()
        ]
        if missing:
            listed = "; ".join(f"{uri} (looked for {path})" for uri, path in missing[:5])
            more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
            raise RobotLoadError(
                f"{self.urdf_path}: {len(missing)} mesh file(s) not found: {listed}{more}. "
                "Set PENDANT_PACKAGE_PATH to the folder holding the package",
                spec=self.name,
            )

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, dof={self.dof}, tcp={self.tcp_frame!r})"

    # ------------------------------------------------------------------ checking input
    def _check_q(self, q, argument: str = "q") -> np.ndarray:
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (self.dof,):
            a = q
        else:
            try:
                a = np.asarray(q, dtype=float)
            except (TypeError, ValueError) as exc:
                raise InvalidInputError(
                    f"expected {self.dof} numbers, got {q!r}", argument=argument
                ) from exc
            if a.shape != (self.dof,):
                raise InvalidInputError(
                    f"expected shape ({self.dof},) (joints {', '.join(self.joint_names)}), got "
                    f"shape {a.shape}",
                    argument=argument,
                )
        # one dot product is non-finite exactly when a value is NaN or inf (or absurdly large)
        if not math.isfinite(float(a @ a)):
            raise InvalidInputError(f"values must be finite, got {a.tolist()}", argument=argument)
        return a

    @staticmethod
    def _check_transform(T, argument: str) -> np.ndarray:
        if type(T) is np.ndarray and T.dtype == np.float64:
            a = T
        else:
            try:
                a = np.asarray(T, dtype=float)
            except (TypeError, ValueError) as exc:
                raise InvalidInputError("expected a 4x4 transform", argument=argument) from exc
        if a.shape != (4, 4):
            raise InvalidInputError(
                f"expected a 4x4 transform, got shape {a.shape}", argument=argument
            )
        # plain floats: a dozen scalar checks cost less than one numpy call each
        (r00, r01, r02, x), (r10, r11, r12, y), (r20, r21, r22, z), last = a.tolist()
        if not all(map(math.isfinite, (r00, r01, r02, r10, r11, r12, r20, r21, r22, x, y, z))):
            raise InvalidInputError("values must be finite", argument=argument)
        if last != [0.0, 0.0, 0.0, 1.0]:
            raise InvalidInputError("the last row must be (0, 0, 0, 1)", argument=argument)
        c0 = (r00 * r00 + r10 * r10 + r20 * r20, r00 * r01 + r10 * r11 + r20 * r21)
        c1 = (r01 * r01 + r11 * r11 + r21 * r21, r01 * r02 + r11 * r12 + r21 * r22)
        c2 = (r02 * r02 + r12 * r12 + r22 * r22, r02 * r00 + r12 * r10 + r22 * r20)
        if (
            max(abs(c0[0] - 1), abs(c1[0] - 1), abs(c2[0] - 1), abs(c0[1]), abs(c1[1]), abs(c2[1]))
            > 1e-6
        ):
            raise InvalidInputError("the rotation part is not a rotation matrix", argument=argument)
        det = (
            r00 * (r11 * r22 - r12 * r21)
            - r01 * (r10 * r22 - r12 * r20)
            + r02 * (r10 * r21 - r11 * r20)
        )
        if det < 0:
            raise InvalidInputError(
                "the rotation part is a reflection (det < 0)", argument=argument
            )
        return a

    def _check_twist(self, v, argument: str) -> np.ndarray:
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError("expected a twist of 6 numbers", argument=argument) from exc
        rows = len(self._task_rows)
        if a.shape == (rows,) and rows != 6:
            full = np.zeros(6)
            full[list(self._task_rows)] = a
            a = full
        if a.shape != (6,):
            raise InvalidInputError(
                f"expected (vx, vy, vz, wx, wy, wz) or the {rows} task rows "
                f"{[_ROW_NAMES[i] for i in self._task_rows]}, got shape {a.shape}",
                argument=argument,
            )
        if not np.all(np.isfinite(a)):
            raise InvalidInputError("values must be finite", argument=argument)
        return a

    def within_limits(self, q, *, tolerance: float = 1e-9) -> bool:
        """True when every joint value is within its position limits."""
        q = self._check_q(q)
        return bool(np.all(q >= self._lower - tolerance) and np.all(q <= self._upper + tolerance))

    def clip(self, q) -> np.ndarray:
        """`q` clamped into the joint position limits."""
        return np.clip(np.asarray(q, dtype=float), self._lower, self._upper)

    # ------------------------------------------------------------------ kinematics
    def fk(self, q) -> np.ndarray:
        """Forward kinematics: ``T_base_tcp`` (4x4) at joint values `q` [rad or m]."""
        q = self._check_q(q)
        with self._lock:
            pin.forwardKinematics(self._model, self._data, q)
            return pin.updateFramePlacement(self._model, self._data, self._fid).homogeneous

    def frame_pose(self, q, frame: str) -> np.ndarray:
        """``T_base_frame`` (4x4) of any frame of the model at `q`."""
        q = self._check_q(q)
        if frame not in self._frame_names:
            raise UnknownFrameError(frame, self._frame_names)
        with self._lock:
            pin.forwardKinematics(self._model, self._data, q)
            fid = self._model.getFrameId(frame)
            return pin.updateFramePlacement(self._model, self._data, fid).homogeneous

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian at the TCP, 6 x n: rows (vx, vy, vz, wx, wy, wz) in the base
        frame, so that ``[v; w] = J @ qdot`` (the chapter's eq. 3.1); v is the velocity of the
        TCP point itself."""
        q = self._check_q(q)
        with self._lock:
            return _frame_jacobian(
                self._model, self._data, q, self._fid, pin.LOCAL_WORLD_ALIGNED
            ).copy()

    def sample(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """Poses and task Jacobians at many configurations at once.

        Args:
            Q: (N, n) joint values.

        Returns:
            (tcp, J): (N, 4, 4) poses ``T_base_tcp`` and (N, m, n) task Jacobians.
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.dof or not np.all(np.isfinite(Q)):
            raise InvalidInputError(f"expected finite (N, {self.dof}) joint values", argument="Q")
        model, data, fid, nv = self._model, self._data, self._fid, self.dof
        n = len(Q)
        tcp = np.empty((n, 4, 4))
        J6 = np.empty((n, 6, nv))
        jac, lwa, oMf = pin.computeFrameJacobian, pin.LOCAL_WORLD_ALIGNED, data.oMf
        with self._lock:
            if nv == 1:  # eigenpy returns a one-column matrix as a vector
                for k in range(n):
                    J6[k] = jac(model, data, Q[k], fid, lwa).reshape(6, 1)
                    tcp[k] = oMf[fid].homogeneous
            else:
                for k in range(n):
                    J6[k] = jac(model, data, Q[k], fid, lwa)
                    tcp[k] = oMf[fid].homogeneous
        rows = list(self._task_rows)
        return tcp, (J6 if len(rows) == 6 else J6[:, rows])

    def fk_positions(self, Q) -> np.ndarray:
        """(N, 3) TCP positions [m] at (N, n) joint values."""
        Q = np.asarray(Q, dtype=float)
        model, data, fid = self._model, self._data, self._fid
        out = np.empty((len(Q), 3))
        with self._lock:
            for k in range(len(Q)):
                pin.forwardKinematics(model, data, Q[k])
                out[k] = pin.updateFramePlacement(model, data, fid).translation
        return out

    def task_jacobian(self, q) -> np.ndarray:
        """The rows :attr:`task_rows` of :meth:`jacobian`."""
        return self.jacobian(q)[list(self._task_rows)]

    def _find_task_rows(self) -> tuple[int, ...]:
        rng = np.random.default_rng(0)
        lo = np.where(np.isfinite(self._lower), self._lower, -math.pi)
        hi = np.where(np.isfinite(self._upper), self._upper, math.pi)
        peak = np.zeros(6)
        for _ in range(16):
            q = rng.uniform(lo, hi)
            J = _frame_jacobian(self._model, self._data, q, self._fid, pin.LOCAL_WORLD_ALIGNED)
            peak = np.maximum(peak, np.abs(J).max(axis=1))
        moving = [i for i in range(6) if peak[i] > 1e-9]
        if self.dof < 6:
            moving = [i for i in moving if i < 3]
        return tuple(moving)

    # ------------------------------------------------------------------ singularities
    def singularity(self, q) -> Singularity:
        """Singularity measures at `q` over the task directions (see :class:`Singularity`)."""
        q = self._check_q(q)
        with self._lock:
            J6 = _frame_jacobian(
                self._model, self._data, q, self._fid, pin.LOCAL_WORLD_ALIGNED
            ).copy()
            measures = self._six_axis_measures(q) if self._industrial_6r else {}
        J = J6[list(self._task_rows)]
        U, s, _ = np.linalg.svd(J)
        m = len(self._task_rows)
        s_full = np.zeros(m)
        s_full[: len(s)] = s  # fewer joints than rows: the missing singular values are zero
        sigma_min = float(s_full[-1])
        lost = np.zeros(6)
        lost[list(self._task_rows)] = U[:, m - 1]
        # a sign convention so that the direction is stable between calls
        k = int(np.argmax(np.abs(lost)))
        if lost[k] < 0:
            lost = -lost
        if measures:
            kind = min(measures, key=measures.get)
        else:
            lin, ang = np.linalg.norm(lost[:3]), np.linalg.norm(lost[3:])
            vec = lost[:3] if lin >= ang else lost[3:]
            vec = vec / max(np.linalg.norm(vec), 1e-300)
            kind = ("along" if lin >= ang else "about") + " ({:+.2f}, {:+.2f}, {:+.2f})".format(
                *vec
            )
        return Singularity(
            sigma_min=sigma_min,
            manipulability=float(np.prod(s_full)),
            condition=float(s_full[0] / sigma_min) if sigma_min > 0 else math.inf,
            kind=kind,
            lost_direction=_readonly(lost),
            singular_values=_readonly(s_full),
            measures=measures,
        )

    def _is_industrial_6r(self) -> bool:
        """True for a 6R arm whose axes 2 and 3 are parallel (the industrial geometry, UR
        included): the arms whose singularities have the names wrist, elbow and shoulder."""
        if self.dof != 6 or not all(self._revolute):
            return False
        q = self.clip(np.random.default_rng(1).uniform(-1, 1, 6))
        axes, _ = self._axes(q)
        return bool(np.linalg.norm(np.cross(axes[1], axes[2])) <= 1e-6)

    def _axes(self, q):
        """Joint axis directions and joint origins in the base frame (after FK at q)."""
        J = pin.computeJointJacobians(self._model, self._data, q).reshape(6, self.dof)
        axes = [J[3:, i].copy() for i in range(self.dof)]
        points = [self._data.oMi[i + 1].translation.copy() for i in range(self.dof)]
        return axes, points

    def _six_axis_measures(self, q) -> dict[str, float]:
        axes, points = self._axes(q)
        z = [a / np.linalg.norm(a) for a in axes]
        wrist = float(np.linalg.norm(np.cross(z[3], z[5])))
        # wrist point W: where axis 4 (or, with axis 4 parallel to 2, its trace in the arm plane)
        # meets the wrist
        if np.linalg.norm(np.cross(z[3], z[1])) < 1e-6:
            w_elbow = points[3]
        else:
            w_elbow = _closest_point(points[3], z[3], points[4], z[4])
        n2 = z[1]

        def planar(v):
            return v - (v @ n2) * n2

        a, b = planar(points[2] - points[1]), planar(w_elbow - points[2])
        elbow = float(abs(np.cross(a, b) @ n2) / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-12))
        p56 = _closest_point(points[4], z[4], points[5], z[5])
        n12 = np.cross(z[0], z[1])
        reach = np.linalg.norm(a) + np.linalg.norm(b) + 1e-9
        if np.linalg.norm(n12) < 1e-9:
            shoulder = 1.0
        else:
            shoulder = float(abs((p56 - points[0]) @ (n12 / np.linalg.norm(n12))) / reach)
        return {"wrist": wrist, "elbow": elbow, "shoulder": shoulder}

    # ------------------------------------------------------------------ inverse velocity
    def inverse_velocity(
        self, q, v, *, damping: float = 1e-2, threshold: float = 1e-2
    ) -> np.ndarray:
        """Joint rates [rad/s or m/s] that produce the TCP twist `v` at `q`.

        ``J^-1 v`` (the chapter's eq. 3.12) for a square, regular task Jacobian; the
        minimum-norm ``J^+ v`` for redundant arms. Near a singularity (sigma_min below
        `threshold`) the solution is damped least squares with a damping that grows smoothly
        to `damping` at the singularity, so the rates stay bounded by ``|v| / (2 damping)``.

        Args:
            q: Joint values [rad or m].
            v: Twist (vx, vy, vz [m/s], wx, wy, wz [rad/s]) in the base frame, or only the
                :attr:`task_rows` of it. Uncontrolled rows are ignored.
        """
        q = self._check_q(q)
        v = self._check_twist(v, "v")
        J = self.task_jacobian(q)
        return _damped_solve(J, v[list(self._task_rows)], damping, threshold)

    def rmrc_step(
        self,
        q,
        T_desired,
        twist_desired=None,
        *,
        dt: float,
        gain: float = 20.0,
        damping: float = 1e-2,
        respect_limits: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One step of resolved motion rate control (Whitney 1969; the chapter's section 3.3):
        ``qdot = J^+ (xdot_d + K (x_d - x))``.

        The pose error ``x_d - x`` is the position difference [m] and the rotation vector of
        ``R_d R^T`` [rad] in the base frame (the chapter writes Euler-angle differences; those
        are not an angular velocity, the rotation vector is). Joint rates are scaled down
        together to respect the velocity limits, and a joint at a position limit only moves
        away from it, so jogging out of a limit or a singularity always works.

        Args:
            q: Current joint values.
            T_desired: Desired pose ``T_base_tcp`` (4x4).
            twist_desired: Feed-forward twist (6,) [m/s, rad/s], default zero.
            dt: Step duration [s].
            gain: K [1/s].

        Returns:
            (q_next, qdot): joint values after `dt` and the joint rates used.
        """
        q = self._check_q(q)
        Td = self._check_transform(T_desired, "T_desired")
        xd_dot = (
            np.zeros(6)
            if twist_desired is None
            else self._check_twist(twist_desired, "twist_desired")
        )
        if not (math.isfinite(dt) and dt > 0):
            raise InvalidInputError(f"must be a positive duration [s], got {dt}", argument="dt")
        T = self.fk(q)
        err = np.concatenate([Td[:3, 3] - T[:3, 3], _rotvec(Td[:3, :3] @ T[:3, :3].T)])
        cmd = xd_dot + gain * err
        qdot = self.inverse_velocity(q, cmd, damping=damping)
        if respect_limits:
            scale = np.max(np.abs(qdot) / self._velocity)
            if scale > 1.0:
                qdot = qdot / scale
            # at a limit, only motion away from it
            at_low = (q <= self._lower + 1e-12) & (qdot < 0)
            at_high = (q >= self._upper - 1e-12) & (qdot > 0)
            qdot = np.where(at_low | at_high, 0.0, qdot)
        q_next = q + qdot * dt
        if respect_limits:
            q_next = self.clip(q_next)
        return q_next, qdot

    # ------------------------------------------------------------------ inverse kinematics
    def ik(
        self, T_target, seed=None, *, restarts: int = 50, max_iterations: int = 100
    ) -> np.ndarray:
        """Joint values within the limits that put the TCP at `T_target`, nearest to `seed`.

        Arms with fewer than six axes solve the position only (the translation of
        `T_target`). Closed-form solutions are used where the arm's geometry is recognised
        (UR family, spherical-wrist arms), Newton-Raphson with damped least squares otherwise,
        from the seed first and then from random restarts.

        Args:
            T_target: ``T_base_tcp`` (4x4) [m].
            seed: Joint values to stay near (default :attr:`home`).
            restarts: Random restarts allowed when the seed does not converge.

        Raises:
            UnreachableError: no solution within the joint limits; carries the residual.
        """
        T = self._check_transform(T_target, "T_target")
        seed = self._home if seed is None else self._check_q(seed, "seed")
        if self._closed_form is not None:  # pure arithmetic: no shared Pinocchio data
            return self._ik_closed_form(T, seed)
        with self._lock:
            return self._ik_numeric(T, seed, restarts=restarts, max_iterations=max_iterations)

    def ik_solutions(self, T_target, *, seeds: int = 200) -> list[np.ndarray]:
        """The distinct solutions (branches) for `T_target` within limits: all of them for a
        closed-form arm, those found from `seeds` random seeds otherwise. Each branch appears
        once (joint values differing by 2 pi count as the same branch); sorted."""
        T = self._check_transform(T_target, "T_target")
        with self._lock:
            found: list[np.ndarray] = []
            if self._closed_form is not None:
                for row in self._closed_form.solutions(T):
                    if np.all(np.isfinite(row)):
                        q = self._nearest_equivalent(row, self._home)
                        if q is not None and self._residual(q, T) is not None:
                            found.append(q)
            else:
                rng = np.random.default_rng(7)
                for _ in range(seeds):
                    q = self._newton(T, self._random_q(rng), 100)
                    if q is not None:
                        found.append(q)
        distinct: list[np.ndarray] = []
        for q in found:
            wrapped = _wrap(q, self._revolute)
            if all(
                np.max(np.abs(_wrap(wrapped - _wrap(d, self._revolute), self._revolute))) > 1e-4
                for d in distinct
            ):
                distinct.append(q)
        distinct.sort(key=lambda q: tuple(np.round(q, 6)))
        return distinct

    def ik_path(self, T_path, seed) -> IkPathResult:
        """Inverse kinematics at every sample of a path, each warm-started from the previous
        one so that the arm stays on one branch (what keeps a LIN on one configuration).

        Closed-form arms solve all samples at once and follow, sample to sample, the branch
        nearest to the previous one; other arms use Newton from the previous sample. Revolute
        joints are unwrapped along the path (no 2 pi jumps). The path stops at the first sample
        without a solution within limits.

        Args:
            T_path: (N, 4, 4) TCP poses [m].
            seed: Joint values the path starts from (the first sample is solved nearest it).
        """
        T_path = np.asarray(T_path, dtype=float)
        if T_path.ndim != 3 or T_path.shape[1:] != (4, 4) or not np.all(np.isfinite(T_path)):
            raise InvalidInputError("expected finite (N, 4, 4) poses", argument="T_path")
        seed = self._check_q(seed, "seed")
        with self._lock:
            if self._closed_form is not None and len(T_path) > 1:
                return self._ik_path_closed_form(T_path, seed)
            return self._ik_path_numeric(T_path, seed)

    def _ik_path_numeric(self, T_path, seed) -> IkPathResult:
        out = np.empty((len(T_path), self.dof))
        q = seed
        for k in range(len(T_path)):
            q_new = self._newton(T_path[k], q, 30)
            if q_new is None:
                return self._path_failure(out[:k], T_path[k], q)
            out[k] = q_new
            q = q_new
        return IkPathResult(out)

    def _path_failure(self, done, T, q_prev) -> IkPathResult:
        """Why the path has no solution at T: a joint limit (a solution exists without the
        limits) or the workspace."""
        lo, hi = self._lower, self._upper
        try:
            self._lower = np.full(self.dof, -np.inf)
            self._upper = np.full(self.dof, np.inf)
            q = self._newton(T, q_prev, 60)
        finally:
            self._lower, self._upper = lo, hi
        if q is not None:
            over = np.maximum(lo - q, q - hi)
            return IkPathResult(
                done, failed_at=len(done), reason="joint-limit", joint=int(np.argmax(over))
            )
        pin.forwardKinematics(self._model, self._data, q_prev)
        p = pin.updateFramePlacement(self._model, self._data, self._fid).translation
        return IkPathResult(
            done,
            failed_at=len(done),
            reason="unreachable",
            residual=float(np.linalg.norm(p - T[:3, 3])),
        )

    def _ik_path_closed_form(self, T_path, seed) -> IkPathResult:
        Q = self._closed_form.solutions_batch(T_path)  # (N, B, n), NaN: no such branch
        N, B, n = Q.shape
        two_pi = _TWO_PI
        # first sample: the branch nearest the seed
        d0 = (Q[0] - seed + math.pi) % two_pi - math.pi
        d0 = np.sum(d0 * d0, axis=1)
        d0[np.isnan(d0)] = np.inf
        b = int(np.argmin(d0))
        if not np.isfinite(d0[b]):
            return self._path_failure(np.empty((0, n)), T_path[0], seed)
        # follow branch b while it stays the nearest to itself from sample to sample; where
        # another branch is nearer (branches meet at singularities), switch to it
        chain = np.empty(N, dtype=int)
        chain[0] = b
        failed, start = None, 1
        while start < N:
            prev = Q[start - 1 : N - 1, b]
            # angles are in (-pi, pi]: the wrapped difference is min(|d|, 2 pi - |d|)
            step = np.abs(Q[start:N] - prev[:, None, :])
            np.minimum(step, two_pi - step, out=step)
            dist = np.einsum("kbi,kbi->kb", step, step)
            dist[np.isnan(dist)] = np.inf
            best = np.argmin(dist, axis=1)
            # leave b where another branch is nearer, or where b itself ends (NaN: when no
            # branch is left there, argmin of all-inf rows may well be b)
            off = np.flatnonzero((best != b) | ~np.isfinite(dist[:, b]))
            if off.size == 0 and np.isfinite(dist[-1, b]):
                chain[start:] = b
                break
            j = int(off[0]) if off.size else len(best) - 1
            chain[start : start + j] = b
            k = start + j
            if not np.isfinite(dist[j, best[j]]):
                failed = k
                break
            b = int(best[j])
            chain[k] = b
            start = k + 1
        K = N if failed is None else failed
        Qc = Q[np.arange(K), chain[:K]]
        steps = np.diff(Qc, axis=0)
        steps = (steps + math.pi) % two_pi - math.pi
        q0 = seed + ((Qc[0] - seed + math.pi) % two_pi - math.pi)
        q = np.concatenate([q0[None], q0 + np.cumsum(steps, axis=0)]) if K > 1 else q0[None]
        outside = (q < self._lower - 1e-9) | (q > self._upper + 1e-9)
        if outside.any():
            k = int(np.flatnonzero(outside.any(axis=1))[0])
            joint = int(np.flatnonzero(outside[k])[0])
            return IkPathResult(q[:k], failed_at=k, reason="joint-limit", joint=joint)
        if failed is not None:
            return self._path_failure(q, T_path[K], q[-1])
        return IkPathResult(q)

    # numeric core ---------------------------------------------------------
    def _random_q(self, rng) -> np.ndarray:
        lo = np.maximum(self._lower, -2 * math.pi)
        hi = np.minimum(self._upper, 2 * math.pi)
        return rng.uniform(lo, hi)

    def _residual(self, q, T) -> tuple[float, float] | None:
        """(position, orientation) error if within the 1e-6 m / 1e-6 rad tolerance, else None."""
        pin.forwardKinematics(self._model, self._data, q)
        M = pin.updateFramePlacement(self._model, self._data, self._fid)
        dp = M.translation - T[:3, 3]
        dp = math.sqrt(float(dp @ dp))
        if not self._full_pose:
            return (dp, 0.0) if dp <= 1e-6 else None
        # |R_a - R_b|_F = 2 sqrt(2) sin(angle / 2) ~ sqrt(2) angle for small angles
        dR = M.rotation - T[:3, :3]
        dr = math.sqrt(float(np.einsum("ij,ij->", dR, dR)) / 2.0)
        return (dp, dr) if dp <= 1e-6 and dr <= 1e-6 else None

    def _newton(self, T, q0, max_iterations: int) -> np.ndarray | None:
        """Damped Newton from q0; the converged q within limits, or None."""
        model, data, fid = self._model, self._data, self._fid
        lo, hi = self._lower, self._upper
        q = np.clip(q0, lo, hi)
        if self._full_pose:
            target = pin.SE3(T[:3, :3], T[:3, 3])
            tol2 = IK_TOLERANCE**2
            lam = 1e-8
            for _ in range(max_iterations):
                pin.forwardKinematics(model, data, q)
                iMd = pin.updateFramePlacement(model, data, fid).actInv(target)
                err = pin.log6(iMd).vector
                e2 = float(err @ err)
                if e2 < tol2:
                    return q
                J = _frame_jacobian(model, data, q, fid, pin.LOCAL)
                J = pin.Jlog6(iMd) @ J
                # Levenberg-Marquardt step on err(q + dq) ~ err - J dq
                JJt = J @ J.T
                JJt[np.diag_indices_from(JJt)] += lam + 1e-3 * min(e2, 1.0)
                dq = J.T @ np.linalg.solve(JJt, err)
                step = float(np.max(np.abs(dq)))
                if step > 0.5:  # a full Newton step far from the solution overshoots
                    dq *= 0.5 / step
                q = np.clip(q + dq, lo, hi)
            return None
        rows = list(self._task_rows)
        p_target = T[:3, 3]
        for _ in range(max_iterations):
            pin.forwardKinematics(model, data, q)
            err = p_target - pin.updateFramePlacement(model, data, fid).translation
            if float(err @ err) < IK_TOLERANCE**2:
                return q
            J = _frame_jacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[rows]
            e = err[rows]
            JJt = J @ J.T
            JJt[np.diag_indices_from(JJt)] += 1e-8 + 1e-3 * min(float(e @ e), 1.0)
            dq = J.T @ np.linalg.solve(JJt, e)
            step = float(np.max(np.abs(dq)))
            if step > 0.5:
                dq *= 0.5 / step
            q_new = np.clip(q + dq, lo, hi)
            if np.max(np.abs(q_new - q)) < 1e-14:
                # stuck (e.g. a target off the plane of a planar arm)
                return None if float(err @ err) > 1e-12 else q_new
            q = q_new
        return None

    def _ik_numeric(self, T, seed, *, restarts: int, max_iterations: int) -> np.ndarray:
        q = self._newton(T, seed, max_iterations)
        if q is not None:
            q = self._nearest_equivalent(q, seed) if np.any(self._revolute) else q
            if q is not None:
                return q
        rng = np.random.default_rng(12345)
        candidates = []
        for _ in range(restarts):
            q = self._newton(T, self._random_q(rng), max_iterations)
            if q is not None:
                q = self._nearest_equivalent(q, seed)
                if q is not None:
                    candidates.append(q)
                    if len(candidates) >= 4:
                        break
        if candidates:
            w = 1.0 / self._velocity
            return min(candidates, key=lambda c: float(np.sum(((c - seed) * w) ** 2)))
        self._raise_unreachable(T, seed)

    def _raise_unreachable(self, T, seed):
        # best effort residual: least squares without the limit clamp is not needed; report
        # the closest attempt from the seed
        best = self.clip(seed)
        for _ in range(200):
            best, _ = self._rmrc_internal(best, T)
        pin.forwardKinematics(self._model, self._data, best)
        M = pin.updateFramePlacement(self._model, self._data, self._fid)
        dp = float(np.linalg.norm(M.translation - T[:3, 3]))
        dr = float(np.linalg.norm(_rotvec(M.rotation.T @ T[:3, :3]))) if self._full_pose else 0.0
        raise UnreachableError(
            f"{self.name}: no joint solution within limits reaches the target "
            f"(x={T[0, 3] * 1e3:.1f} y={T[1, 3] * 1e3:.1f} z={T[2, 3] * 1e3:.1f} mm)",
            position_error=dp,
            orientation_error=dr,
            best_q=best,
        )

    def _rmrc_internal(self, q, T):
        pin.forwardKinematics(self._model, self._data, q)
        M = pin.updateFramePlacement(self._model, self._data, self._fid)
        err = np.concatenate([T[:3, 3] - M.translation, _rotvec(T[:3, :3] @ M.rotation.T)])
        J = _frame_jacobian(self._model, self._data, q, self._fid, pin.LOCAL_WORLD_ALIGNED)[
            list(self._task_rows)
        ]
        dq = _damped_solve(J, err[list(self._task_rows)], 5e-2, 1.0)
        step = float(np.max(np.abs(dq))) if dq.size else 0.0
        if step > 0.2:
            dq *= 0.2 / step
        return self.clip(q + dq), None

    def _nearest_equivalent(self, q, seed) -> np.ndarray | None:
        """`q` with each revolute joint shifted by a multiple of 2 pi to be nearest the seed
        while within limits; None when some joint cannot be brought within limits."""
        out = np.array(q, dtype=float)
        for i in range(self.dof):
            if not self._revolute[i]:
                if not (self._lower[i] - 1e-9 <= out[i] <= self._upper[i] + 1e-9):
                    return None
                continue
            lo, hi = self._lower[i], self._upper[i]
            k_lo = math.ceil((lo - 1e-9 - out[i]) / (2 * math.pi))
            k_hi = math.floor((hi + 1e-9 - out[i]) / (2 * math.pi))
            if k_lo > k_hi:
                return None
            k = round((seed[i] - out[i]) / (2 * math.pi))
            k = min(max(k, k_lo), k_hi)
            out[i] = min(max(out[i] + 2 * math.pi * k, lo), hi)
        return out

    def _ik_closed_form(self, T, seed) -> np.ndarray:
        # the closed form is exact (checked against Pinocchio when it was recognised): no
        # residual check here
        q = self._closed_form.nearest(
            T, seed.tolist(), self._lower_list, self._upper_list, self._w_list
        )
        if q is None:
            with self._lock:
                self._raise_unreachable(T, seed)
        # the limits were widened by 1e-9 for the search: clamp back onto them
        return np.array(
            [
                lo if v < lo else hi if v > hi else v
                for v, lo, hi in zip(q, self._lo_exact, self._hi_exact, strict=True)
            ]
        )


def _frame_jacobian(model, data, q, fid, reference) -> np.ndarray:
    # eigenpy hands a one-column matrix back as a vector: keep it 6 x nv
    return pin.computeFrameJacobian(model, data, q, fid, reference).reshape(6, model.nv)


def _closest_point(p1, d1, p2, d2) -> np.ndarray:
    """Midpoint of the common perpendicular of two lines (p + t d); p1 when parallel."""
    n = np.cross(d1, d2)
    nn = float(n @ n)
    if nn < 1e-12:
        return p1
    r = p2 - p1
    t1 = float(np.cross(r, d2) @ n) / nn
    t2 = float(np.cross(r, d1) @ n) / nn
    return 0.5 * ((p1 + t1 * d1) + (p2 + t2 * d2))


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a 3x3 rotation matrix."""
    return pin.log3(R)


def _wrap(q: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    return np.where(revolute, (q + math.pi) % (2 * math.pi) - math.pi, q)


def _damped_solve(J: np.ndarray, v: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """J^+ v with singular-value-dependent damping (Nakamura/Maciejewski).

    lambda^2 = damping^2 (1 - (sigma_min / threshold)^2) when sigma_min < threshold, else 0:
    exact inverse (square J) or minimum-norm pseudo-inverse (wide J) away from singularities.
    """
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = s[-1] if len(s) == min(m, n) and m <= n else 0.0
    lam2 = 0.0
    if sigma_min < threshold:
        lam2 = damping**2 * (1.0 - (sigma_min / threshold) ** 2)
    inv = s / (s**2 + lam2) if lam2 > 0 else np.where(s > 1e-12, 1.0 / np.maximum(s, 1e-300), 0.0)
    return Vt.T @ (inv * (U.T @ v))
